#pragma once
/// @file run_file_writer.hpp
/// Writes a run file (HDF5, schema v1; layout in docs/HDF5_LAYOUT.md, names in
/// schema/src/h5_layout.hpp).
///
///   auto writer = RunFileWriter::create("run.h5", meta);
///   writer.append_events(batch);   // any number of batches, time non-decreasing across batches
///   writer.append_frame(frame);    // N×3 positions and velocities, N = meta.particles.size()
///   writer.append_ledger(record);
///   writer.flush();                // optional: everything so far reaches the file (H5Fflush)
///   writer.close();                // /meta complete = 1, end_time and counts
///
/// Events are buffered column by column and written one whole chunk (chunk_rows rows) per
/// dataset per H5Dwrite; flush() also writes the partial chunk, which the next full write
/// overwrites, so every write starts on a chunk boundary. Not thread-safe: one thread per writer.
///
/// A writer destroyed without close() writes what it holds and closes the file with
/// complete = 0 (a run that did not finish), swallowing errors.
///
/// Crash safety (docs/HDF5_LAYOUT.md "Crash safety"): a process killed at any moment leaves no
/// file at `path` (killed inside create()) or one that opens, says complete = 0 and holds exactly
/// the rows of the last flush(). HDF5 writes no metadata between flushes (metadata cache
/// evictions are off; after a flush a cache past 1 MiB is emptied by reopening the file). After a
/// failed write (IoError: a full disk) the file is sealed: it keeps what the last flush wrote,
/// nothing more reaches it, and every later call throws IoError.
#include "drumbeat/schema/checkpoint.hpp"
#include "drumbeat/schema/compression.hpp"
#include "drumbeat/schema/event_batch.hpp"
#include "drumbeat/schema/frame.hpp"
#include "drumbeat/schema/ledger_record.hpp"
#include "drumbeat/schema/run_meta.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace drumbeat::schema {

struct RunFileWriterOptions {
    /// Events per chunk and per write. 65,536 rows: 512 KiB of time, 768 KiB of position,
    /// 256 KiB per f4 column, 64 KiB per u1 column; 2.5 MiB per chunk row (3 MiB with ids).
    std::size_t chunk_rows = 65536;
    /// K: one time-index entry every K rows (row j·K and its time).
    std::size_t index_stride = 8192;
    /// Filters of the event columns and the frame arrays (compression.hpp); unset: the scene's
    /// `output.compression` (RunMeta::scene_json), kDefaultCompression when it has none. The
    /// time index, /frames/time and the ledger are never compressed (small, and read first).
    /// A compressed file keeps one frame per chunk (each frame chunk written once) and uses
    /// HDF5's file-space strategy NONE, so that space freed by a rewritten chunk is never reused
    /// before the next flush (docs/HDF5_LAYOUT.md "Crash safety"). Its event columns only ever
    /// receive whole chunks: a flush writes the rows after the last one into /events_tail.
    std::optional<Compression> compression;
};

class RunFileWriter {
public:
    /// Creates `path` (replacing a regular file there) with /meta, /particles, the empty columns
    /// and counts 0, built as `path` + ".part", flushed, renamed to `path` and reopened; a path
    /// that names something other than a regular file is written through. Throws IoError if the
    /// file cannot be created or the file there is in use (check_not_in_use), SchemaMismatch if
    /// `meta` is inconsistent (particle table columns of different lengths, a species table over
    /// 255 entries), ConfigError for zero options or a compression that is unknown or cannot encode
    /// here (pointer /output/compression).
    static RunFileWriter create(const std::filesystem::path& path, const RunMeta& meta,
                                const RunFileWriterOptions& options = {});

    /// Throws IoError when `path` is a file another process holds open through HDF5 (its file
    /// lock: a run writing it, or a reader): create() refuses to replace it (the other writer
    /// would go on writing a file no longer in the directory, and its run be lost). Nothing
    /// when `path` does not exist or is not a regular file, or HDF5_USE_FILE_LOCKING=FALSE
    /// (no process locks then). Touches nothing.
    static void check_not_in_use(const std::filesystem::path& path);

    /// Opens the existing run file `path` to continue it from `checkpoint` (one of its own,
    /// read_checkpoints): every /events, /frames and /ledger dataset is cut back to the rows the
    /// file held when the checkpoint was taken, /meta says complete = 0 (stop_reason removed)
    /// and the writer then appends as one made by create() would have. IoError if the file
    /// cannot be opened for writing (HDF5's file lock: another process has it open),
    /// SchemaMismatch if it holds fewer rows than the checkpoint counts.
    static RunFileWriter resume(const std::filesystem::path& path, const Checkpoint& checkpoint,
                                const RunFileWriterOptions& options = {});

    RunFileWriter(RunFileWriter&&) noexcept;
    RunFileWriter& operator=(RunFileWriter&&) noexcept;
    RunFileWriter(const RunFileWriter&) = delete;
    RunFileWriter& operator=(const RunFileWriter&) = delete;
    ~RunFileWriter();

    /// Appends a batch. Throws SchemaMismatch if the batch is invalid (EventBatch::validate), its
    /// first time precedes the last event written, or it has ids when earlier batches had none
    /// (or none when they had). /events/ids is created with the first non-empty batch that has ids.
    void append_events(const EventBatch& batch);
    /// Appends a frame; throws SchemaMismatch unless it holds 3·N values per array, N the particle
    /// count of the meta, or if its time precedes the previous frame.
    void append_frame(const Frame& frame);
    void append_ledger(const LedgerRecord& record);
    /// Writes all buffered rows and the time index, H5Fflush, then the counts, H5Fflush again
    /// (so that the counts on disk never point past rows on disk). A compressed file writes the
    /// rows after the last whole chunk into /events_tail (docs/HDF5_LAYOUT.md).
    void flush();
    /// For tests of what a kill leaves: `observer` is called inside flush() and close() at each
    /// step between two writes to the file, with the step's name ("chunks flushed", "tail
    /// written", "rows flushed", "counts written", "last chunk flushed", "tail removed"); the
    /// file on disk is then what a kill at that moment leaves.
    void observe_flush_steps(std::function<void(const char* step)> observer);
    /// flush(), marks /meta complete = 1 with end_time and the counts, closes the file. end_time
    /// defaults to the latest time seen in events, frames and ledger.
    void close();
    void close(double end_time);

    /// Sets the /meta attribute `stop_reason` (string, at most 4,096 bytes kept) that says why a
    /// run did not finish (docs/HDF5_LAYOUT.md); it reaches the file with the next flush or
    /// close. Replaces an earlier reason.
    void set_stop_reason(const std::string& reason);

    /// Writes everything (flush()), then `checkpoint` into /checkpoint with the counts of now
    /// (docs/HDF5_LAYOUT.md "Checkpoints"); a kill at any moment leaves the previous checkpoint
    /// valid. Sets checkpoint's counts and sequence.
    void write_checkpoint(Checkpoint& checkpoint);
    /// Starts `checkpoint` as the next checkpoint of the file: its slot is marked invalid, and
    /// checkpoint.writer set, so that the arrays checkpoint.drain() hands over go into the file
    /// as they are made. write_checkpoint(checkpoint) then writes the arrays it still holds and
    /// commits it; until then the previous checkpoint stays the valid one (a kill, or a
    /// capture that fails, leaves it so). A begun checkpoint that is never committed is
    /// dropped by the next begin_checkpoint or write_checkpoint of another.
    void begin_checkpoint(Checkpoint& checkpoint);
    /// Sets (or replaces) a string attribute of /meta (the parent of a branched run); it
    /// reaches the file with the next flush.
    void set_meta_string(const std::string& name, const std::string& value);
    /// Replaces /meta/scene (a resumed run given a longer duration names the scene it now ran).
    void set_scene_json(const std::string& scene_json);
    /// Sets (or replaces) a f8 attribute of /meta.
    void set_meta_number(const std::string& name, double value);

    [[nodiscard]] std::uint64_t event_count() const noexcept;
    [[nodiscard]] std::uint64_t frame_count() const noexcept;
    [[nodiscard]] std::uint64_t ledger_count() const noexcept;
    [[nodiscard]] const std::filesystem::path& path() const noexcept;
    /// The compression in use.
    [[nodiscard]] Compression compression() const noexcept;

private:
    struct Impl;
    explicit RunFileWriter(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m_impl;
};

} // namespace drumbeat::schema
