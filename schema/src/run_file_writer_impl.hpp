#pragma once
// The state of a RunFileWriter (run_file_writer.hpp) and what it does with it, shared by the
// writer's two source files: run_file_writer.cpp (create, append, flush, close) and
// run_file_resume.cpp (resume from a checkpoint, write checkpoints, edit /meta). Private to
// schema/src.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "h5_column.hpp"
#include "h5_crash_safety.hpp"
#include "h5_event_tail.hpp"
#include "h5_io.hpp"
#include "h5_layout.hpp"
#include "h5_meta.hpp"
#include "run_file_checkpoint.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <limits>
#include <memory>
#include <optional>

namespace drumbeat::schema {

namespace L = h5_layout;

inline constexpr hsize_t kIndexChunk = 4096;
inline constexpr hsize_t kLedgerChunk = 1024;
inline constexpr hsize_t kFrameChunkBytes = 1 << 20;
inline constexpr hsize_t kMaxFramesPerChunk = 64;
/// Metadata held in HDF5's cache (its on-disk size) above which a flush also closes and reopens
/// the file: with evictions off the cache keeps every entry touched since the open, and a chunk
/// index node of 2 KiB on disk takes about 15 KiB of memory (its keys unpacked), so 1 MiB of
/// metadata is about 8 MiB of memory (measured: docs/HDF5_LAYOUT.md "Crash safety").
inline constexpr std::size_t kCacheReopenBytes = std::size_t{1} << 20;

inline H5Handle make_group(hid_t file, const char* name, const std::string& path) {
    return H5Handle::group(H5Gcreate2(file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                           fmt::format("file {}, group {}", path, name));
}

struct RunFileWriter::Impl {
    std::filesystem::path file_path;
    std::string path; // file_path as a string, for messages
    RunFileWriterOptions options;
    Compression compression = Compression::none;
    std::size_t particles = 0;

    H5Handle fapl; // h5_no_eviction_access, for create and every reopen
    H5Handle file, meta, events, frames, ledger;
    H5Column time, position, pair, energy, energy_normal, energy_tangential, energy_rolling,
        impact_speed, kind, ids, index_time, index_row;
    H5Column frame_time, frame_position, frame_velocity;
    std::array<H5Column, kLedgerColumns.size()> ledger_columns;
    // Compressed files: the rows after the last whole chunk, rewritten in place by each flush
    // (h5_event_tail.hpp); whether whole chunks were written since the last flush.
    H5EventTail tail;
    bool chunks_since_flush = false;
    std::function<void(const char*)> flush_observer; // observe_flush_steps

    // Buffered rows [chunk_start, chunk_start + buffered), one vector per column.
    std::uint64_t chunk_start = 0;
    std::size_t buffered = 0;
    std::vector<double> b_time;
    std::vector<float> b_position, b_energy, b_normal, b_tangential, b_rolling, b_speed;
    std::vector<std::uint8_t> b_pair, b_kind;
    std::vector<std::uint32_t> b_ids;
    // Time-index entries not yet in the file.
    std::vector<double> pending_index_time;
    std::vector<std::uint64_t> pending_index_row;

    std::optional<bool> has_ids;
    double last_event_time = -std::numeric_limits<double>::infinity();
    double last_frame_time = -std::numeric_limits<double>::infinity();
    double last_time = 0.0; // latest time of anything written, the default end_time
    std::uint64_t frame_rows = 0;
    std::uint64_t ledger_rows = 0;
    bool open = false;
    std::string seal_reason; // why the file was sealed after a failed write; empty if it was not
    /// A checkpoint begun and not yet committed (RunFileWriter::begin_checkpoint), or null.
    std::unique_ptr<CheckpointSlotWrite> checkpoint_slot;

    [[nodiscard]] std::uint64_t events_total() const { return chunk_start + buffered; }
    /// Whether the event columns only ever receive whole chunks (a compressed file).
    [[nodiscard]] bool tailed() const { return compression != Compression::none; }
    [[nodiscard]] std::string where() const { return fmt::format("file {}", path); }

    void create_columns() {
        const hid_t e = events.get();
        const hsize_t c = options.chunk_rows;
        const Compression z = compression;
        const auto column = [&](const char* name, hid_t type, std::vector<hsize_t> shape) {
            return H5Column::create(e, L::kEvents, name, type, std::move(shape), c, path, z);
        };
        time = column(L::kTime, H5T_IEEE_F64LE, {});
        position = column(L::kPosition, H5T_IEEE_F32LE, {3});
        pair = column(L::kPair, H5T_STD_U8LE, {});
        energy = column(L::kEnergy, H5T_IEEE_F32LE, {});
        energy_normal = column(L::kEnergyNormal, H5T_IEEE_F32LE, {});
        energy_tangential = column(L::kEnergyTangential, H5T_IEEE_F32LE, {});
        energy_rolling = column(L::kEnergyRolling, H5T_IEEE_F32LE, {});
        impact_speed = column(L::kImpactSpeed, H5T_IEEE_F32LE, {});
        kind = column(L::kKind, H5T_STD_U8LE, {});
        index_time =
            H5Column::create(e, L::kEvents, L::kIndexTime, H5T_IEEE_F64LE, {}, kIndexChunk, path);
        index_row =
            H5Column::create(e, L::kEvents, L::kIndexRow, H5T_STD_U64LE, {}, kIndexChunk, path);
        h5_write_attribute<std::uint64_t>(e, L::kIndexStride, options.index_stride,
                                          where() + ", group /events");
        h5_write_attribute<std::uint64_t>(e, L::kChunkRows, options.chunk_rows,
                                          where() + ", group /events");

        const hid_t f = frames.get();
        const hsize_t n = particles;
        const hsize_t frame_bytes = std::max<hsize_t>(12 * n, 1);
        // About 1 MiB per chunk, but at most kMaxFramesPerChunk frames so small runs stay small;
        // compressed, one frame per chunk (a chunk rewritten by every frame would be compressed
        // again each time, and would move).
        const hsize_t frame_chunk =
            z != Compression::none
                ? 1
                : std::clamp<hsize_t>(kFrameChunkBytes / frame_bytes, 1, kMaxFramesPerChunk);
        frame_time = H5Column::create(f, L::kFrames, L::kTime, H5T_IEEE_F64LE, {}, 1024, path);
        frame_position = H5Column::create(f, L::kFrames, L::kPosition, H5T_IEEE_F32LE, {n, 3},
                                          frame_chunk, path, z);
        frame_velocity = H5Column::create(f, L::kFrames, L::kVelocity, H5T_IEEE_F32LE, {n, 3},
                                          frame_chunk, path, z);

        for (std::size_t k = 0; k < kLedgerColumns.size(); ++k) {
            const std::string name(kLedgerColumns[k]);
            ledger_columns[k] = H5Column::create(ledger.get(), L::kLedger, name, H5T_IEEE_F64LE, {},
                                                 kLedgerChunk, path);
        }
    }

    /// Every chunked column's index created before the file is renamed into place, so that no
    /// flush adds an index to a dataset header (docs/HDF5_LAYOUT.md "Created whole").
    void allocate_indexes() {
        for (H5Column* c : {&time, &position, &pair, &energy, &energy_normal, &energy_tangential,
                            &energy_rolling, &impact_speed, &kind, &index_time, &index_row,
                            &frame_time, &frame_position, &frame_velocity}) {
            c->allocate_index();
        }
        for (H5Column& c : ledger_columns) {
            c.allocate_index();
        }
    }

    /// Opens the file built by create() again, at its final name, with every group and column.
    void reopen() {
        file = H5Handle(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get()), H5Fclose,
                        "H5Fopen (reopen run file)", where());
        const auto group = [&](const char* name) {
            return H5Handle::group(H5Gopen2(file.get(), name, H5P_DEFAULT),
                                   fmt::format("{}, group {}", where(), name));
        };
        meta = group(L::kMeta);
        events = group(L::kEvents);
        frames = group(L::kFrames);
        ledger = group(L::kLedger);
        const hid_t e = events.get();
        time = H5Column::open(e, L::kEvents, L::kTime, {}, path);
        position = H5Column::open(e, L::kEvents, L::kPosition, {3}, path);
        pair = H5Column::open(e, L::kEvents, L::kPair, {}, path);
        energy = H5Column::open(e, L::kEvents, L::kEnergy, {}, path);
        energy_normal = H5Column::open(e, L::kEvents, L::kEnergyNormal, {}, path);
        energy_tangential = H5Column::open(e, L::kEvents, L::kEnergyTangential, {}, path);
        energy_rolling = H5Column::open(e, L::kEvents, L::kEnergyRolling, {}, path);
        impact_speed = H5Column::open(e, L::kEvents, L::kImpactSpeed, {}, path);
        kind = H5Column::open(e, L::kEvents, L::kKind, {}, path);
        index_time = H5Column::open(e, L::kEvents, L::kIndexTime, {}, path);
        index_row = H5Column::open(e, L::kEvents, L::kIndexRow, {}, path);
        if (has_ids && *has_ids) {
            ids = H5Column::open(e, L::kEvents, L::kIds, {2}, path);
        }
        if (tailed() && H5EventTail::exists(file.get(), path)) {
            tail = H5EventTail::open(file.get(), path);
            if (ids.valid() && !tail.column(H5EventTail::kIdsColumn).valid()) {
                tail.add_ids(path);
            }
        }
        const hid_t f = frames.get();
        const hsize_t n = particles;
        frame_time = H5Column::open(f, L::kFrames, L::kTime, {}, path);
        frame_position = H5Column::open(f, L::kFrames, L::kPosition, {n, 3}, path);
        frame_velocity = H5Column::open(f, L::kFrames, L::kVelocity, {n, 3}, path);
        for (std::size_t k = 0; k < kLedgerColumns.size(); ++k) {
            ledger_columns[k] =
                H5Column::open(ledger.get(), L::kLedger, std::string(kLedgerColumns[k]), {}, path);
        }
    }

    void allocate_buffers() {
        const std::size_t c = options.chunk_rows;
        b_time.resize(c);
        b_position.resize(3 * c);
        b_energy.resize(c);
        b_normal.resize(c);
        b_tangential.resize(c);
        b_rolling.resize(c);
        b_speed.resize(c);
        b_pair.resize(c);
        b_kind.resize(c);
    }

    /// Writes the buffered rows from chunk_start (a chunk boundary) and the pending index.
    void write_buffer() {
        write_rows(time, position, pair, energy, energy_normal, energy_tangential, energy_rolling,
                   impact_speed, kind, ids, chunk_start);
        write_index();
    }

    /// Writes the buffered rows into the event tail, from its row 0, and the pending index;
    /// creates the tail at the first flush (a file closed without one, e.g. by repack, never
    /// has it).
    void write_tail() {
        if (!tail.valid()) {
            tail = H5EventTail::create(file.get(), options.chunk_rows, ids.valid(), path);
        }
        const auto t = [&](std::size_t k) -> H5Column& { return tail.column(k); };
        write_rows(t(0), t(1), t(2), t(3), t(4), t(5), t(6), t(7), t(8), t(9), 0);
        write_index();
    }

    /// Writes the buffered rows into the given columns (in H5EventTail::specs() order) at `r`.
    void write_rows(H5Column& c_time, H5Column& c_position, H5Column& c_pair, H5Column& c_energy,
                    H5Column& c_normal, H5Column& c_tangential, H5Column& c_rolling,
                    H5Column& c_speed, H5Column& c_kind, H5Column& c_ids, hsize_t r) {
        const hsize_t n = buffered;
        if (n > 0) {
            c_time.write(r, n, H5T_NATIVE_DOUBLE, b_time.data());
            c_position.write(r, n, H5T_NATIVE_FLOAT, b_position.data());
            c_pair.write(r, n, H5T_NATIVE_UINT8, b_pair.data());
            c_energy.write(r, n, H5T_NATIVE_FLOAT, b_energy.data());
            c_normal.write(r, n, H5T_NATIVE_FLOAT, b_normal.data());
            c_tangential.write(r, n, H5T_NATIVE_FLOAT, b_tangential.data());
            c_rolling.write(r, n, H5T_NATIVE_FLOAT, b_rolling.data());
            c_speed.write(r, n, H5T_NATIVE_FLOAT, b_speed.data());
            c_kind.write(r, n, H5T_NATIVE_UINT8, b_kind.data());
            if (c_ids.valid()) {
                c_ids.write(r, n, H5T_NATIVE_UINT32, b_ids.data());
            }
        }
    }

    /// Writes the pending time-index entries.
    void write_index() {
        if (!pending_index_time.empty()) {
            const hsize_t at = index_time.rows();
            index_time.write(at, pending_index_time.size(), H5T_NATIVE_DOUBLE,
                             pending_index_time.data());
            index_row.write(at, pending_index_row.size(), H5T_NATIVE_UINT64,
                            pending_index_row.data());
            pending_index_time.clear();
            pending_index_row.clear();
        }
    }

    void write_counts(double end_time, bool complete) {
        const std::string w = where() + ", group /meta";
        const hid_t m = meta.get();
        h5_write_attribute<double>(m, L::kEndTime, end_time, w);
        h5_write_attribute<std::uint64_t>(m, L::kEventCount, events_total(), w);
        h5_write_attribute<std::uint64_t>(m, L::kFrameCount, frame_rows, w);
        h5_write_attribute<std::uint64_t>(m, L::kLedgerCount, ledger_rows, w);
        h5_write_attribute<std::uint8_t>(m, L::kComplete, complete ? 1 : 0, w);
    }

    void h5_flush() { h5_check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "H5Fflush", where()); }

    /// RunFileWriter::observe_flush_steps.
    void observe(const char* step) const {
        if (flush_observer) {
            flush_observer(step);
        }
    }

    /// Two phases: the rows and the structure that reaches them (extents, chunk index) first,
    /// then the counts of /meta that make them readable. A kill during the first H5Fflush leaves
    /// the previous counts, which point only at rows already on disk.
    /// A compressed file writes the rows after the last whole chunk into the event tail instead,
    /// and first flushes the whole chunks written since the last flush: once their extent is on
    /// disk, rows of the previous counts that the tail held are in the columns (a chunk was
    /// completed), so the tail may be overwritten; when no chunk was completed the tail's
    /// flushed rows are rewritten with the same bytes.
    void flush() {
        if (tailed()) {
            if (chunks_since_flush) {
                h5_flush();
                chunks_since_flush = false;
                observe("chunks flushed");
            }
            write_tail();
            observe("tail written");
        } else {
            write_buffer();
        }
        h5_flush();
        observe("rows flushed");
        write_counts(last_time, false);
        observe("counts written");
        h5_flush();
        bound_cache();
    }

    /// Right after a flush everything in the metadata cache is on disk: if the cache has grown
    /// past kCacheReopenBytes, closing and reopening the file empties it without writing anything
    /// new (H5Fclose writes nothing dirty; it may only lower the end-of-allocation mark). A file
    /// moved or deleted during the run is not reopened; its cache just grows.
    void bound_cache() {
        if (h5_metadata_cache_bytes(file.get(), where()) > kCacheReopenBytes &&
            h5_path_names_file(file.get(), file_path)) {
            close_all();
            reopen();
            open = true;
        }
    }

    /// A clean close: the buffered rows into the columns (a compressed file's last chunk, written
    /// once) and flushed, so the columns alone hold every row the counts of the last flush name;
    /// then the event tail removed, the counts and `complete` written and flushed.
    void close_run(double end_time) {
        write_buffer();
        h5_flush();
        observe("last chunk flushed");
        if (tail.valid()) {
            tail.close();
            H5EventTail::remove(file.get(), path);
            observe("tail removed");
        }
        write_counts(end_time, true);
        observe("counts written");
        h5_flush();
        close_all();
    }

    /// Closes every object, the file last, reporting failures.
    void close_all() {
        open = false;
        tail.close();
        for (H5Column* c : {&time, &position, &pair, &energy, &energy_normal, &energy_tangential,
                            &energy_rolling, &impact_speed, &kind, &ids, &index_time, &index_row,
                            &frame_time, &frame_position, &frame_velocity}) {
            *c = H5Column();
        }
        for (H5Column& c : ledger_columns) {
            c = H5Column();
        }
        for (H5Handle* g : {&meta, &events, &frames, &ledger}) {
            g->close(where());
        }
        file.close(where());
    }

    void require_open(const char* operation) const {
        h5_quiet_errors(); // per thread: the recorder may write from another thread
        if (!open) {
            throw InternalError(
                fmt::format("RunFileWriter::{} on {} after close()", operation, path));
        }
        if (!seal_reason.empty()) {
            throw IoError(fmt::format("run file {}: not written since a write failed ({}); it "
                                      "holds what its last flush wrote",
                                      path, seal_reason));
        }
    }

    /// Runs `write`; if HDF5 fails (IoError: a full disk, an I/O error), seals the file first
    /// (h5_seal_file: it keeps what the last flush wrote, and closes cleanly) and rethrows.
    template <class Write>
    void guarded(Write&& write) {
        try {
            write();
        } catch (const IoError& e) {
            seal(e.what());
            throw;
        }
    }

    void seal(const std::string& reason) noexcept {
        if (seal_reason.empty()) {
            seal_reason = reason.empty() ? "HDF5 error" : reason;
            h5_seal_file(file.get());
        }
    }
};

} // namespace drumbeat::schema
