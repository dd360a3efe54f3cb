#pragma once
/// @file run_file_checkpoint.hpp
/// The /checkpoint group of a run file (docs/HDF5_LAYOUT.md "Checkpoints"): two slots written
/// in turn and a committed sequence number written last, so that a process killed while it
/// writes a checkpoint leaves the previous one valid.
#include "drumbeat/schema/checkpoint.hpp"
#include "h5_handle.hpp"

#include <optional>
#include <string>
#include <vector>

namespace drumbeat::schema {

/// Writes `cp` (its counts already set) as the next checkpoint of `file` (open read-write):
/// its sequence becomes the committed one + 1. Three H5Fflush: the slot marked invalid, then
/// its arrays and attributes, then its sequence and /checkpoint committed.
void h5_write_checkpoint(hid_t file, Checkpoint& cp, const std::string& path);

/// A checkpoint being written (h5_write_checkpoint in three calls, between which the file may
/// be closed and reopened: no handle is held): begin marks its slot invalid on disk (flushed)
/// and sets cp's sequence; write_slot_array adds one array; commit writes the clock and
/// counts, flushes, then commits the sequence (and keeps a copy when cp.keep).
struct CheckpointSlotWrite {
    std::uint64_t sequence = 0;
    std::uint64_t arrays = 0; ///< written so far
};
CheckpointSlotWrite h5_begin_checkpoint(hid_t file, Checkpoint& cp, const std::string& path);
void h5_write_slot_array(hid_t file, CheckpointSlotWrite& slot, const CheckpointArray& a,
                         const std::string& path);
void h5_commit_checkpoint(hid_t file, const CheckpointSlotWrite& slot, const Checkpoint& cp,
                          const std::string& path);

/// Which arrays a read of checkpoints takes: none (`arrays` false), or those of the checkpoint
/// of `sequence` (0: of every one), only the ones named in `names` (empty: all), those of
/// `sparse` by their masks' rows.
struct CheckpointArraysWanted {
    bool arrays = true;
    std::uint64_t sequence = 0;
    const std::vector<std::string>* names = nullptr;
    const std::vector<SparseRows>* sparse = nullptr; ///< arrays read sparse (read_checkpoint)
    /// arrays left in the file (Checkpoint::deferred), or none
    const std::function<bool(const std::string&)>* deferred = nullptr;
    /// of as many rows as the arrays read: every array read sparse by it (Checkpoint::read_rows)
    const CheckpointArray* row_mask = nullptr;
};

/// The valid checkpoints of `file` (the last two committed slots and the kept ones), oldest
/// first; empty when there are none. `with_arrays`: read the arrays too (else only the clock
/// and the counts).
std::vector<Checkpoint> h5_read_checkpoints(hid_t file, const std::string& path, bool with_arrays);
std::vector<Checkpoint> h5_read_checkpoints(hid_t file, const std::string& path,
                                            const CheckpointArraysWanted& wanted);

/// Test hook: DRUMBEAT_TEST_KILL_IN_CHECKPOINT=N makes the process SIGKILL itself in the middle
/// of writing checkpoint number N (after 16 of its arrays, of some 45; nothing committed).
std::optional<std::uint64_t> h5_checkpoint_kill_sequence();

} // namespace drumbeat::schema
