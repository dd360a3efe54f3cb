// RunFileWriter: resume from a checkpoint, write checkpoints, edit /meta (the rest:
// run_file_writer.cpp; the state both share: run_file_writer_impl.hpp).
#include "h5_file_open.hpp"
#include "run_file_writer_impl.hpp"

namespace drumbeat::schema {

namespace {

/// Rows of the shortest of the event columns that exist.
std::uint64_t shortest_stored(const std::vector<H5Column*>& columns) {
    std::uint64_t n = std::numeric_limits<std::uint64_t>::max();
    for (const H5Column* c : columns) {
        if (c->valid()) {
            n = std::min<std::uint64_t>(n, c->rows());
        }
    }
    return n;
}

} // namespace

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
        const H5Handle file = h5_open_file(s.path, H5F_ACC_RDWR, s.fapl.get(),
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
    // A compressed file cut by a kill holds rows [E, event_count) in its event tail: read
    // through it (E = the shortest event column, as the reader does).
    const std::uint64_t stored = s.tailed() ? shortest_stored(event_columns) : 0;
    if (s.tailed()) {
        const std::uint64_t committed = h5_read_attribute<std::uint64_t>(
            s.meta.get(), L::kEventCount, s.where() + ", group /meta");
        if (committed > stored && s.tail.valid()) {
            for (std::size_t k = 0; k < event_columns.size(); ++k) {
                if (event_columns[k]->valid()) {
                    H5Column t = std::move(s.tail.column(k));
                    const hsize_t rows = std::min<hsize_t>(committed - stored, t.rows());
                    event_columns[k]->attach_tail(std::move(t), stored, rows);
                }
            }
        }
    }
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
    // The partial chunk back into the buffers: the next write rewrites it whole (a compressed
    // file: the next flush writes it into the event tail).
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
    if (s.tailed()) {
        // Back to the writer's columns (the tail's own datasets reopened), whole chunks only.
        for (H5Column* c : event_columns) {
            c->detach_tail();
        }
        if (s.tail.valid()) {
            s.tail.close();
            s.tail = H5EventTail::open(s.file.get(), s.path);
        }
        if (s.chunk_start < stored) {
            // The tail is to hold rows the file's counts do not place there: first make the
            // counts name only rows of whole chunks that stay (docs/HDF5_LAYOUT.md).
            h5_write_attribute<std::uint64_t>(s.meta.get(), L::kEventCount, s.chunk_start,
                                              s.where() + ", group /meta");
            h5_write_attribute<std::uint8_t>(s.meta.get(), L::kComplete, 0,
                                             s.where() + ", group /meta");
            s.h5_flush();
        }
        s.chunks_since_flush = true;
    }
    const std::uint64_t keep = s.tailed() ? s.chunk_start : e;
    for (H5Column* c : event_columns) {
        if (c->valid()) {
            c->truncate(keep);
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
    const bool begun = s.checkpoint_slot && checkpoint.writer &&
                       s.checkpoint_slot->sequence == checkpoint.sequence;
    s.guarded([&] {
        s.flush();
        checkpoint.event_count = s.events_total();
        checkpoint.frame_count = s.frame_rows;
        checkpoint.ledger_count = s.ledger_rows;
        if (!begun) {
            s.checkpoint_slot.reset(); // (a begun one never committed stays invalid)
            h5_write_checkpoint(s.file.get(), checkpoint, s.path);
            return;
        }
        checkpoint.drain();
        checkpoint.writer = nullptr;
        const auto slot = std::move(s.checkpoint_slot);
        h5_commit_checkpoint(s.file.get(), *slot, checkpoint, s.path);
    });
}

void RunFileWriter::begin_checkpoint(Checkpoint& checkpoint) {
    Impl& s = *m_impl;
    s.require_open("begin_checkpoint");
    s.checkpoint_slot.reset();
    s.guarded([&] {
        s.flush();
        s.checkpoint_slot = std::make_unique<CheckpointSlotWrite>(
            h5_begin_checkpoint(s.file.get(), checkpoint, s.path));
    });
    CheckpointSlotWrite* slot = s.checkpoint_slot.get();
    checkpoint.writer = [&s, slot](CheckpointArray&& a) {
        if (s.checkpoint_slot.get() != slot) {
            throw InternalError(fmt::format("file {}: a checkpoint array {} after its checkpoint "
                                            "was dropped",
                                            s.path, a.name));
        }
        s.require_open("a checkpoint's array");
        s.guarded([&] { h5_write_slot_array(s.file.get(), *slot, a, s.path); });
    };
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

} // namespace drumbeat::schema
