#include "drumbeat/schema/run_file_writer.hpp"

#include "drumbeat/schema/error.hpp"
#include "h5_column.hpp"
#include "h5_crash_safety.hpp"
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
#include <optional>

namespace drumbeat::schema {

namespace L = h5_layout;

namespace {

constexpr hsize_t kIndexChunk = 4096;
constexpr hsize_t kLedgerChunk = 1024;
constexpr hsize_t kFrameChunkBytes = 1 << 20;
constexpr hsize_t kMaxFramesPerChunk = 64;
/// Metadata held in HDF5's cache (its on-disk size) above which a flush also closes and reopens
/// the file: with evictions off the cache keeps every entry touched since the open, and a chunk
/// index node of 2 KiB on disk takes about 15 KiB of memory (its keys unpacked), so 1 MiB of
/// metadata is about 8 MiB of memory (measured: docs/HDF5_LAYOUT.md "Crash safety").
constexpr std::size_t kCacheReopenBytes = std::size_t{1} << 20;

H5Handle make_group(hid_t file, const char* name, const std::string& path) {
    return H5Handle::group(H5Gcreate2(file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                           fmt::format("file {}, group {}", path, name));
}

} // namespace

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

    [[nodiscard]] std::uint64_t events_total() const { return chunk_start + buffered; }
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
        const hsize_t r = chunk_start;
        const hsize_t n = buffered;
        if (n > 0) {
            time.write(r, n, H5T_NATIVE_DOUBLE, b_time.data());
            position.write(r, n, H5T_NATIVE_FLOAT, b_position.data());
            pair.write(r, n, H5T_NATIVE_UINT8, b_pair.data());
            energy.write(r, n, H5T_NATIVE_FLOAT, b_energy.data());
            energy_normal.write(r, n, H5T_NATIVE_FLOAT, b_normal.data());
            energy_tangential.write(r, n, H5T_NATIVE_FLOAT, b_tangential.data());
            energy_rolling.write(r, n, H5T_NATIVE_FLOAT, b_rolling.data());
            impact_speed.write(r, n, H5T_NATIVE_FLOAT, b_speed.data());
            kind.write(r, n, H5T_NATIVE_UINT8, b_kind.data());
            if (ids.valid()) {
                ids.write(r, n, H5T_NATIVE_UINT32, b_ids.data());
            }
        }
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

    /// Two phases: the rows and the structure that reaches them (extents, chunk index) first,
    /// then the counts of /meta that make them readable. A kill during the first H5Fflush leaves
    /// the previous counts, which point only at rows already on disk.
    void flush() {
        write_buffer();
        h5_flush();
        write_counts(last_time, false);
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

    /// Closes every object, the file last, reporting failures.
    void close_all() {
        open = false;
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

RunFileWriter::RunFileWriter(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
RunFileWriter::RunFileWriter(RunFileWriter&&) noexcept = default;
RunFileWriter& RunFileWriter::operator=(RunFileWriter&&) noexcept = default;

RunFileWriter::~RunFileWriter() {
    if (m_impl && m_impl->open) {
        try {
            if (m_impl->seal_reason.empty()) {
                m_impl->guarded([&] { m_impl->flush(); });
            }
        } catch (...) { // NOLINT(bugprone-empty-catch): a destructor cannot report
        }
        try {
            m_impl->close_all();
        } catch (...) { // NOLINT(bugprone-empty-catch): a destructor cannot report
        }
    }
}

RunFileWriter RunFileWriter::create(const std::filesystem::path& path, const RunMeta& meta,
                                    const RunFileWriterOptions& options) {
    h5_quiet_errors();
    if (options.chunk_rows == 0 || options.index_stride == 0) {
        throw ConfigError("", fmt::format("run file {}: chunk_rows ({}) and index_stride ({}) "
                                          "must be at least 1",
                                          path.string(), options.chunk_rows, options.index_stride));
    }
    auto impl = std::make_unique<Impl>();
    impl->file_path = path;
    impl->path = path.string();
    impl->options = options;
    impl->compression =
        options.compression ? *options.compression : scene_compression(meta.scene_json);
    if (const std::string why = compression_unavailable(impl->compression); !why.empty()) {
        throw ConfigError("/output/compression",
                          fmt::format("run file {}: compression \"{}\": {}", impl->path,
                                      compression_name(impl->compression), why));
    }
    impl->particles = meta.particles.size();
    // A regular file (or none) at RUN: built as RUN.part, closed, renamed to RUN and reopened,
    // so that from the moment RUN exists it is a file that opens (layout, meta, counts 0,
    // complete 0). Anything else at RUN (a link, a device) is written through, as given.
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status status = fs::symlink_status(path, ec);
    const bool via_part = !fs::exists(status) || fs::is_regular_file(status);
    const fs::path build = via_part ? h5_part_path(path) : path;
    if (via_part && fs::exists(status) && !fs::remove(path, ec)) {
        throw IoError(fmt::format("cannot replace the run file {}: {}", impl->path, ec.message()));
    }
    impl->fapl = h5_no_eviction_access(impl->where());
    const H5Handle fcpl = h5_file_creation(impl->compression != Compression::none, impl->where());
    impl->file = H5Handle(H5Fcreate(build.c_str(), H5F_ACC_TRUNC, fcpl.get(), impl->fapl.get()),
                          H5Fclose, "H5Fcreate (create run file)", impl->where());
    try {
        h5_write_meta(impl->file.get(), meta, impl->path);
        impl->meta = H5Handle::group(H5Gopen2(impl->file.get(), L::kMeta, H5P_DEFAULT),
                                     impl->where() + ", group /meta");
        impl->events = make_group(impl->file.get(), L::kEvents, impl->path);
        impl->frames = make_group(impl->file.get(), L::kFrames, impl->path);
        impl->ledger = make_group(impl->file.get(), L::kLedger, impl->path);
        impl->create_columns();
        impl->write_counts(0.0, false);
        if (via_part) {
            impl->close_all();
            fs::rename(build, path, ec);
            if (ec) {
                throw IoError(fmt::format("cannot rename {} to the run file {}: {}", build.string(),
                                          impl->path, ec.message()));
            }
            impl->reopen();
        } else {
            impl->h5_flush();
        }
    } catch (...) {
        impl.reset(); // closes what is open
        if (via_part) {
            fs::remove(build, ec);
        }
        throw;
    }
    impl->allocate_buffers();
    impl->open = true;
    return RunFileWriter(std::move(impl));
}

RunFileWriter RunFileWriter::resume(const std::filesystem::path& path, const Checkpoint& cp,
                                    const RunFileWriterOptions& options) {
    h5_quiet_errors();
    auto impl = std::make_unique<Impl>();
    Impl& s = *impl;
    s.file_path = path;
    s.path = path.string();
    s.options = options;
    s.fapl = h5_no_eviction_access(s.where());
    {
        // What reopen() needs to know: the particle count, whether /events/ids exists, the
        // chunk rows and index stride the file was made with, its compression.
        const H5Handle file(H5Fopen(s.path.c_str(), H5F_ACC_RDWR, s.fapl.get()), H5Fclose,
                            "H5Fopen (resume run file)", s.where());
        const H5Handle events = H5Handle::group(H5Gopen2(file.get(), L::kEvents, H5P_DEFAULT),
                                                s.where() + ", group /events");
        const H5Handle meta = H5Handle::group(H5Gopen2(file.get(), L::kMeta, H5P_DEFAULT),
                                              s.where() + ", group /meta");
        s.has_ids = h5_has_link(events.get(), L::kIds, s.where());
        s.options.chunk_rows = h5_read_attribute<std::uint64_t>(events.get(), L::kChunkRows,
                                                                s.where() + ", group /events");
        s.options.index_stride = h5_read_attribute<std::uint64_t>(events.get(), L::kIndexStride,
                                                                  s.where() + ", group /events");
        const H5Handle particles = H5Handle::group(H5Gopen2(file.get(), L::kParticles, H5P_DEFAULT),
                                                   s.where() + ", group /particles");
        s.particles = h5_dataset_length(particles.get(), L::kParticleSpecies, s.where());
        s.compression = scene_compression(h5_read_string(meta.get(), L::kScene, s.where()));
    }
    s.reopen();
    s.open = true;
    if (!*s.has_ids) {
        s.has_ids.reset(); // decided by the first batch, as after create()
    }
    const auto short_of = [&](const H5Column& c, std::uint64_t want) {
        if (c.rows() < want) {
            throw SchemaMismatch(fmt::format("{}: {} rows where the checkpoint at t = {} s counts "
                                             "{}",
                                             c.where(), c.rows(), cp.time, want));
        }
    };
    const std::uint64_t e = cp.event_count;
    const std::vector<H5Column*> event_columns{&s.time,           &s.position,
                                               &s.pair,           &s.energy,
                                               &s.energy_normal,  &s.energy_tangential,
                                               &s.energy_rolling, &s.impact_speed,
                                               &s.kind,           &s.ids};
    const std::vector<H5Column*> frame_columns{&s.frame_time, &s.frame_position, &s.frame_velocity};
    // Every check before the first change: a refused resume leaves the file as it was.
    for (H5Column* c : event_columns) {
        if (c->valid()) {
            short_of(*c, e);
        }
    }
    for (H5Column* c : frame_columns) {
        short_of(*c, cp.frame_count);
    }
    for (H5Column& c : s.ledger_columns) {
        short_of(c, cp.ledger_count);
    }
    for (H5Column* c : event_columns) {
        if (c->valid()) {
            c->truncate(e);
        }
    }
    const std::uint64_t stride = s.options.index_stride;
    s.index_time.truncate((e + stride - 1) / stride);
    s.index_row.truncate((e + stride - 1) / stride);
    for (H5Column* c : frame_columns) {
        c->truncate(cp.frame_count);
    }
    for (H5Column& c : s.ledger_columns) {
        c.truncate(cp.ledger_count);
    }
    // The partial chunk back into the buffers: the next write rewrites it whole.
    s.allocate_buffers();
    if (s.ids.valid()) {
        s.b_ids.resize(2 * s.options.chunk_rows);
    }
    s.chunk_start = e / s.options.chunk_rows * s.options.chunk_rows;
    s.buffered = static_cast<std::size_t>(e - s.chunk_start);
    if (s.buffered > 0) {
        const hsize_t r = s.chunk_start;
        const hsize_t n = s.buffered;
        s.time.read(r, n, H5T_NATIVE_DOUBLE, s.b_time.data());
        s.position.read(r, n, H5T_NATIVE_FLOAT, s.b_position.data());
        s.pair.read(r, n, H5T_NATIVE_UINT8, s.b_pair.data());
        s.energy.read(r, n, H5T_NATIVE_FLOAT, s.b_energy.data());
        s.energy_normal.read(r, n, H5T_NATIVE_FLOAT, s.b_normal.data());
        s.energy_tangential.read(r, n, H5T_NATIVE_FLOAT, s.b_tangential.data());
        s.energy_rolling.read(r, n, H5T_NATIVE_FLOAT, s.b_rolling.data());
        s.impact_speed.read(r, n, H5T_NATIVE_FLOAT, s.b_speed.data());
        s.kind.read(r, n, H5T_NATIVE_UINT8, s.b_kind.data());
        if (s.ids.valid()) {
            s.ids.read(r, n, H5T_NATIVE_UINT32, s.b_ids.data());
        }
    }
    if (e > 0) {
        s.time.read(e - 1, 1, H5T_NATIVE_DOUBLE, &s.last_event_time);
        s.last_time = s.last_event_time;
    }
    s.frame_rows = cp.frame_count;
    if (s.frame_rows > 0) {
        s.frame_time.read(s.frame_rows - 1, 1, H5T_NATIVE_DOUBLE, &s.last_frame_time);
        s.last_time = std::max(s.last_time, s.last_frame_time);
    }
    s.ledger_rows = cp.ledger_count;
    if (s.ledger_rows > 0) {
        double t = 0;
        s.ledger_columns[0].read(s.ledger_rows - 1, 1, H5T_NATIVE_DOUBLE, &t);
        s.last_time = std::max(s.last_time, t);
    }
    if (h5_has_attribute(s.meta.get(), L::kStopReason, s.where())) {
        h5_check(H5Adelete(s.meta.get(), L::kStopReason), "H5Adelete", s.where() + ", /meta");
    }
    s.guarded([&] { s.flush(); }); // complete = 0 and the counts of the checkpoint
    return RunFileWriter(std::move(impl));
}

void RunFileWriter::write_checkpoint(Checkpoint& checkpoint) {
    Impl& s = *m_impl;
    s.require_open("write_checkpoint");
    s.guarded([&] {
        s.flush();
        checkpoint.event_count = s.events_total();
        checkpoint.frame_count = s.frame_rows;
        checkpoint.ledger_count = s.ledger_rows;
        h5_write_checkpoint(s.file.get(), checkpoint, s.path);
    });
}

void RunFileWriter::set_meta_string(const std::string& name, const std::string& value) {
    Impl& s = *m_impl;
    s.require_open("set_meta_string");
    h5_write_string_attribute(s.meta.get(), name.c_str(), value, s.where() + ", group /meta");
}

void RunFileWriter::set_scene_json(const std::string& scene_json) {
    Impl& s = *m_impl;
    s.require_open("set_scene_json");
    const std::string w = s.where() + ", dataset /meta/scene";
    h5_check(H5Ldelete(s.meta.get(), L::kScene, H5P_DEFAULT), "H5Ldelete", w);
    h5_write_string(s.meta.get(), L::kScene, scene_json, w);
}

void RunFileWriter::set_meta_number(const std::string& name, double value) {
    Impl& s = *m_impl;
    s.require_open("set_meta_number");
    h5_write_attribute<double>(s.meta.get(), name.c_str(), value, s.where() + ", group /meta");
}

void RunFileWriter::append_events(const EventBatch& batch) {
    Impl& s = *m_impl;
    s.require_open("append_events");
    s.guarded([&] {
        batch.validate();
        if (batch.empty()) {
            return;
        }
        if (!s.has_ids) {
            s.has_ids = batch.has_ids();
            if (batch.has_ids()) {
                s.ids = H5Column::create(s.events.get(), L::kEvents, L::kIds, H5T_STD_U32LE, {2},
                                         s.options.chunk_rows, s.path, s.compression);
                s.b_ids.resize(2 * s.options.chunk_rows);
            }
        } else if (*s.has_ids != batch.has_ids()) {
            throw SchemaMismatch(fmt::format("run file {}: a batch {} particle ids after {} events "
                                             "{} them; every batch of a run "
                                             "must agree",
                                             s.path, batch.has_ids() ? "with" : "without",
                                             s.events_total(), *s.has_ids ? "with" : "without"));
        }
        const double first = batch.events.front().time;
        if (!(first >= s.last_event_time)) {
            throw SchemaMismatch(fmt::format(
                "run file {}: batch starts at t = {} s, before the last event written (t = {} s); "
                "events must arrive in non-decreasing time",
                s.path, first, s.last_event_time));
        }
        const std::size_t chunk = s.options.chunk_rows;
        const std::uint64_t stride = s.options.index_stride;
        std::size_t k = 0;
        while (k < batch.size()) {
            const std::size_t take = std::min(batch.size() - k, chunk - s.buffered);
            const std::uint64_t row0 = s.events_total();
            // Index entries for the rows j·K in [row0, row0 + take).
            for (std::uint64_t r = (row0 + stride - 1) / stride * stride; r < row0 + take;
                 r += stride) {
                s.pending_index_row.push_back(r);
                s.pending_index_time.push_back(batch.events[k + (r - row0)].time);
            }
            const std::size_t b = s.buffered;
            for (std::size_t m = 0; m < take; ++m) {
                const CollisionEvent& e = batch.events[k + m];
                s.b_time[b + m] = e.time;
                std::memcpy(&s.b_position[3 * (b + m)], e.position, sizeof(e.position));
                s.b_pair[b + m] = e.pair;
                s.b_energy[b + m] = e.energy();
                s.b_normal[b + m] = e.energy_normal;
                s.b_tangential[b + m] = e.energy_tangential;
                s.b_rolling[b + m] = e.energy_rolling;
                s.b_speed[b + m] = e.impact_speed;
                s.b_kind[b + m] = static_cast<std::uint8_t>(e.kind);
            }
            if (s.ids.valid()) {
                std::memcpy(&s.b_ids[2 * b], &batch.ids[k], take * sizeof(EventIds));
            }
            s.buffered += take;
            k += take;
            if (s.buffered == chunk) {
                s.write_buffer();
                s.chunk_start += chunk;
                s.buffered = 0;
            }
        }
        s.last_event_time = batch.events.back().time;
        s.last_time = std::max(s.last_time, s.last_event_time);
    });
}

void RunFileWriter::append_frame(const Frame& frame) {
    Impl& s = *m_impl;
    s.require_open("append_frame");
    s.guarded([&] {
        frame.validate(s.particles);
        if (!(frame.time >= s.last_frame_time)) {
            throw SchemaMismatch(fmt::format("run file {}: frame at t = {} s follows a frame at "
                                             "t = {} s; frames must be in non-decreasing time",
                                             s.path, frame.time, s.last_frame_time));
        }
        s.frame_time.write(s.frame_rows, 1, H5T_NATIVE_DOUBLE, &frame.time);
        s.frame_position.write(s.frame_rows, 1, H5T_NATIVE_FLOAT, frame.position.data());
        s.frame_velocity.write(s.frame_rows, 1, H5T_NATIVE_FLOAT, frame.velocity.data());
        ++s.frame_rows;
        s.last_frame_time = frame.time;
        s.last_time = std::max(s.last_time, frame.time);
    });
}

void RunFileWriter::append_ledger(const LedgerRecord& record) {
    Impl& s = *m_impl;
    s.require_open("append_ledger");
    s.guarded([&] {
        std::array<double, kLedgerColumns.size()> values{};
        std::memcpy(values.data(), &record, sizeof(record));
        for (std::size_t k = 0; k < values.size(); ++k) {
            s.ledger_columns[k].write(s.ledger_rows, 1, H5T_NATIVE_DOUBLE, &values[k]);
        }
        ++s.ledger_rows;
        s.last_time = std::max(s.last_time, record.time);
    });
}

void RunFileWriter::flush() {
    m_impl->require_open("flush");
    m_impl->guarded([&] { m_impl->flush(); });
}

void RunFileWriter::close() {
    m_impl->require_open("close");
    close(m_impl->last_time);
}

void RunFileWriter::close(double end_time) {
    Impl& s = *m_impl;
    s.require_open("close");
    s.guarded([&] {
        s.write_buffer();
        s.h5_flush();
        s.write_counts(end_time, true);
        s.h5_flush();
        s.close_all();
    });
}

void RunFileWriter::set_stop_reason(const std::string& reason) {
    Impl& s = *m_impl;
    s.require_open("set_stop_reason");
    constexpr std::size_t kMaxBytes = 4096; // an attribute lives in the object header (64 KiB)
    h5_write_string_attribute(s.meta.get(), L::kStopReason, reason.substr(0, kMaxBytes),
                              s.where() + ", group /meta");
}

std::uint64_t RunFileWriter::event_count() const noexcept {
    return m_impl->events_total();
}
std::uint64_t RunFileWriter::frame_count() const noexcept {
    return m_impl->frame_rows;
}
std::uint64_t RunFileWriter::ledger_count() const noexcept {
    return m_impl->ledger_rows;
}
const std::filesystem::path& RunFileWriter::path() const noexcept {
    return m_impl->file_path;
}
Compression RunFileWriter::compression() const noexcept {
    return m_impl->compression;
}

} // namespace drumbeat::schema
