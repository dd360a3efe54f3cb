#include "run_file_writer_impl.hpp"

#include <cerrno>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace drumbeat::schema {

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
    if (via_part && fs::exists(status)) {
        check_not_in_use(path);
    }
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
        impl->allocate_indexes();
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

void RunFileWriter::check_not_in_use(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        return;
    }
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        return; // not readable: the write that follows reports it
    }
    // HDF5 holds flock(LOCK_EX) while a writer has the file open, LOCK_SH for a reader.
    const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
    ::close(fd); // releases the lock just taken, if it was
    if (held) {
        throw IoError(fmt::format("the run file {} is open in another process (a run writing it, "
                                  "or a reader: HDF5's file lock is held); it is not replaced — "
                                  "give another path, or stop that process first",
                                  path.string()));
    }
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
                if (s.tail.valid()) { // a first batch after a flush
                    s.tail.add_ids(s.path);
                }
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
                s.chunks_since_flush = true;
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

void RunFileWriter::observe_flush_steps(std::function<void(const char* step)> observer) {
    m_impl->flush_observer = std::move(observer);
}

void RunFileWriter::close() {
    m_impl->require_open("close");
    close(m_impl->last_time);
}

void RunFileWriter::close(double end_time) {
    Impl& s = *m_impl;
    s.require_open("close");
    s.guarded([&] { s.close_run(end_time); });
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
