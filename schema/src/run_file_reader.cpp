#include "drumbeat/schema/run_file_reader.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/version.hpp"
#include "event_row_checks.hpp"
#include "h5_chunk_reader.hpp"
#include "h5_column.hpp"
#include "h5_event_tail.hpp"
#include "h5_file_open.hpp"
#include "h5_io.hpp"
#include "h5_layout.hpp"
#include "h5_meta.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <limits>

namespace drumbeat::schema {

namespace L = h5_layout;
namespace C = event_columns;

struct RunFileReader::Impl {
    std::filesystem::path file_path;
    std::string path;
    H5Handle file;
    RunMeta meta;
    bool complete = false;
    double end_time = 0.0;
    // /meta event_count, frame_count, ledger_count: the rows committed by the last flush or
    // close (max when a file lacks them). Rows past them may be extended, unwritten space.
    static constexpr std::uint64_t kUnknownCount = std::numeric_limits<std::uint64_t>::max();
    std::uint64_t committed_events = kUnknownCount;
    std::uint64_t committed_frames = std::numeric_limits<std::uint64_t>::max();
    std::uint64_t committed_ledger = std::numeric_limits<std::uint64_t>::max();

    H5Column time, position, pair, energy, energy_normal, energy_tangential, energy_rolling,
        impact_speed, kind, ids;
    std::uint64_t count = 0;
    std::uint64_t stride = 1;
    // Chunk-wise readers of the analysis columns (read_column_rows).
    ChunkReader time_chunks, position_chunks, pair_chunks, energy_chunks;
    std::vector<double> index_time; // time of row index_row[j]
    std::vector<std::uint64_t> index_row;

    H5Column frame_time, frame_position, frame_velocity;
    std::array<H5Column, kLedgerColumns.size()> ledger_columns;
    std::uint64_t frames = 0;
    std::uint64_t ledger_rows = 0;

    // Every row a read delivers is checked (event_row_checks.hpp); the checks keep the end of
    // the last time block checked, so mutable.
    mutable EventRowChecks checks;

    // Reused read buffers.
    mutable std::vector<double> r_time;
    mutable std::vector<float> r_position, r_f0, r_f1, r_f2, r_speed;
    mutable std::vector<std::uint8_t> r_pair, r_kind;

    [[nodiscard]] std::string where(const char* group) const {
        return fmt::format("file {}, group {}", path, group);
    }

    [[nodiscard]] std::string dataset(const char* group, const char* name) const {
        return fmt::format("file {}: {}/{}", path, group, name);
    }

    /// The numbers of /meta and /particles a reader computes with are finite.
    void check_meta() const { EventRowChecks::check_meta(meta, path); }

    /// Opens the group `name`; SchemaMismatch naming it when the file has none (HDF5 says only
    /// "object 'ledger' doesn't exist").
    H5Handle group(const char* name) const {
        const std::string w = where(name);
        if (!h5_has_link(file.get(), name, w)) {
            throw SchemaMismatch(fmt::format("file {}: group '{}' is missing; allowed: the layout "
                                             "of docs/HDF5_LAYOUT.md (the file is corrupt or not "
                                             "a drumbeat run file)",
                                             path, name));
        }
        return H5Handle::group(H5Gopen2(file.get(), name, H5P_DEFAULT), w);
    }

    void open_events() {
        const std::string w = where(L::kEvents);
        const H5Handle g = group(L::kEvents);
        const hid_t e = g.get();
        time = H5Column::open(e, L::kEvents, L::kTime, {}, path, true);
        position = H5Column::open(e, L::kEvents, L::kPosition, {3}, path, true);
        pair = H5Column::open(e, L::kEvents, L::kPair, {}, path, true);
        energy = H5Column::open(e, L::kEvents, L::kEnergy, {}, path, true);
        energy_normal = H5Column::open(e, L::kEvents, L::kEnergyNormal, {}, path, true);
        energy_tangential = H5Column::open(e, L::kEvents, L::kEnergyTangential, {}, path, true);
        energy_rolling = H5Column::open(e, L::kEvents, L::kEnergyRolling, {}, path, true);
        impact_speed = H5Column::open(e, L::kEvents, L::kImpactSpeed, {}, path, true);
        kind = H5Column::open(e, L::kEvents, L::kKind, {}, path, true);
        if (h5_has_link(e, L::kIds, w)) {
            ids = H5Column::open(e, L::kEvents, L::kIds, {2}, path, true);
        }
        // A file cut by a kill (complete = 0) may hold columns of unequal lengths: the readable
        // rows are the shortest column's, capped at the last flush's count. In a complete file
        // every column has exactly /meta event_count rows; anything else is corruption.
        const std::array<std::pair<const H5Column*, const char*>, 10> columns{
            {{&time, L::kTime},
             {&position, L::kPosition},
             {&pair, L::kPair},
             {&energy, L::kEnergy},
             {&energy_normal, L::kEnergyNormal},
             {&energy_tangential, L::kEnergyTangential},
             {&energy_rolling, L::kEnergyRolling},
             {&impact_speed, L::kImpactSpeed},
             {&kind, L::kKind},
             {&ids, L::kIds}}};
        attach_tail(columns);
        count = committed_events;
        for (const auto& [column, name] : columns) {
            if (!column->valid()) {
                continue;
            }
            if (complete) {
                check_complete_rows(*column, L::kEvents, name, committed_events, L::kEventCount,
                                    time.rows());
            }
            count = std::min<std::uint64_t>(count, column->rows());
        }
        time_chunks = ChunkReader(time, H5T_NATIVE_DOUBLE);
        position_chunks = ChunkReader(position, H5T_NATIVE_FLOAT);
        pair_chunks = ChunkReader(pair, H5T_NATIVE_UINT8);
        energy_chunks = ChunkReader(energy, H5T_NATIVE_FLOAT);
        stride = h5_read_attribute<std::uint64_t>(e, L::kIndexStride, w);
        if (stride == 0) {
            throw SchemaMismatch(fmt::format("{}: index_stride is 0", w));
        }
        const H5Column it = H5Column::open(e, L::kEvents, L::kIndexTime, {}, path, true);
        const H5Column ir = H5Column::open(e, L::kEvents, L::kIndexRow, {}, path, true);
        const std::size_t n = std::min(it.rows(), ir.rows());
        index_time.resize(n);
        index_row.resize(n);
        it.read(0, n, H5T_NATIVE_DOUBLE, index_time.data());
        ir.read(0, n, H5T_NATIVE_UINT64, index_row.data());
        // Keep the consistent prefix (entry j is row j·K, inside the readable rows, times in
        // order).
        std::size_t good = 0;
        while (good < n && index_row[good] == good * stride && index_row[good] < count &&
               (good == 0 || index_time[good] >= index_time[good - 1])) {
            ++good;
        }
        // A complete file has an entry for every row j·K < n (docs/HDF5_LAYOUT.md).
        const std::uint64_t expected = count == 0 ? 0 : (count - 1) / stride + 1;
        if (complete && (good != expected || it.rows() != expected || ir.rows() != expected)) {
            throw SchemaMismatch(fmt::format(
                "{}: /events/index_row and index_time have {} and {} entries, {} of them "
                "consistent, for {} rows with index_stride {}; allowed: {} entries, entry j = "
                "row j*K and its time, times non-decreasing (the file is corrupt)",
                w, it.rows(), ir.rows(), good, count, stride, expected));
        }
        index_time.resize(good);
        index_row.resize(good);
    }

    /// A compressed file cut by a kill holds the rows after its last whole chunk in the event
    /// tail (h5_event_tail.hpp): rows [E, event_count) of every column, E = the shortest event
    /// column, are rows [0, event_count − E) of the tail's.
    template <class Columns>
    void attach_tail(const Columns& columns) {
        if (complete || committed_events == kUnknownCount ||
            !H5EventTail::exists(file.get(), path)) {
            return;
        }
        std::uint64_t stored = kUnknownCount;
        for (const auto& entry : columns) {
            if (entry.first->valid()) {
                stored = std::min<std::uint64_t>(stored, entry.first->rows());
            }
        }
        if (committed_events <= stored) {
            return;
        }
        H5EventTail tail = H5EventTail::open(file.get(), path);
        for (std::size_t k = 0; k < columns.size(); ++k) {
            auto* column = const_cast<H5Column*>(columns[k].first);
            if (!column->valid()) {
                continue;
            }
            H5Column t = std::move(tail.column(k));
            if (!t.valid()) {
                throw SchemaMismatch(fmt::format("{}/{}: missing beside {}/{}", L::kEventsTail,
                                                 columns[k].second, L::kEvents, columns[k].second));
            }
            const hsize_t rows = std::min<hsize_t>(committed_events - stored, t.rows());
            column->attach_tail(std::move(t), stored, rows);
        }
    }

    /// In a complete file a column has exactly the rows of /meta `count_attribute`, or, when
    /// the file has no such count (`committed` unknown), as many as its group's first column.
    void check_complete_rows(const H5Column& column, const char* group, const char* name,
                             std::uint64_t committed, const char* count_attribute,
                             std::uint64_t first_column_rows) const {
        const bool from_meta = committed != kUnknownCount;
        const std::uint64_t expected = from_meta ? committed : first_column_rows;
        if (column.rows() != expected) {
            throw SchemaMismatch(fmt::format(
                "{} has {} rows but the file is marked complete with {} rows{}; allowed: "
                "exactly that many (the file is corrupt)",
                dataset(group, name), column.rows(), expected,
                from_meta ? fmt::format(" (/meta {})", count_attribute)
                          : std::string(" in its group's first column")));
        }
    }

    void open_frames_and_ledger() {
        {
            const H5Handle g = group(L::kFrames);
            const hsize_t n = meta.particles.size();
            frame_time = H5Column::open(g.get(), L::kFrames, L::kTime, {}, path, true);
            frame_position = H5Column::open(g.get(), L::kFrames, L::kPosition, {n, 3}, path, true);
            frame_velocity = H5Column::open(g.get(), L::kFrames, L::kVelocity, {n, 3}, path, true);
            frames = std::min<std::uint64_t>({frame_time.rows(), frame_position.rows(),
                                              frame_velocity.rows(), committed_frames});
            if (complete) {
                for (const auto& [column, name] :
                     {std::pair{&frame_time, L::kTime}, std::pair{&frame_position, L::kPosition},
                      std::pair{&frame_velocity, L::kVelocity}}) {
                    check_complete_rows(*column, L::kFrames, name, committed_frames, L::kFrameCount,
                                        frame_time.rows());
                }
            }
        }
        const H5Handle g = group(L::kLedger);
        ledger_rows = std::numeric_limits<std::uint64_t>::max();
        for (std::size_t k = 0; k < kLedgerColumns.size(); ++k) {
            ledger_columns[k] =
                H5Column::open(g.get(), L::kLedger, std::string(kLedgerColumns[k]), {}, path, true);
            ledger_rows = std::min<std::uint64_t>(ledger_rows, ledger_columns[k].rows());
            if (complete) {
                check_complete_rows(ledger_columns[k], L::kLedger,
                                    std::string(kLedgerColumns[k]).c_str(), committed_ledger,
                                    L::kLedgerCount, ledger_columns[0].rows());
            }
        }
        ledger_rows = std::min(ledger_rows, committed_ledger);
    }
};

RunFileReader::RunFileReader(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
RunFileReader::RunFileReader(RunFileReader&&) noexcept = default;
RunFileReader& RunFileReader::operator=(RunFileReader&&) noexcept = default;
RunFileReader::~RunFileReader() = default;

RunFileReader RunFileReader::open(const std::filesystem::path& path) {
    h5_quiet_errors();
    auto impl = std::make_unique<Impl>();
    impl->file_path = path;
    impl->path = path.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        throw IoError(
            fmt::format("cannot open run file {}: {}", impl->path,
                        std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
    }
    const htri_t is_hdf5 = H5Fis_hdf5(impl->path.c_str());
    if (is_hdf5 <= 0) {
        h5_error_detail(); // clear the stack
        throw IoError(fmt::format("cannot open run file {}: not an HDF5 file (or unreadable); "
                                  "drumbeat run files are HDF5, schema version {}",
                                  impl->path, kSchemaVersion));
    }
    impl->file = h5_open_file(impl->file_path, H5F_ACC_RDONLY, H5P_DEFAULT,
                              "H5Fopen (open run file)", fmt::format("file {}", impl->path));
    impl->meta = h5_read_meta(impl->file.get(), impl->path);
    impl->check_meta();
    impl->checks = EventRowChecks(impl->path, impl->meta.pairs.size(), energy_floors(impl->meta));
    {
        const std::string w = impl->where(L::kMeta);
        const H5Handle g = H5Handle::group(H5Gopen2(impl->file.get(), L::kMeta, H5P_DEFAULT), w);
        if (h5_has_attribute(g.get(), L::kComplete, w)) {
            impl->complete = h5_read_attribute<std::uint8_t>(g.get(), L::kComplete, w) == 1;
        }
        if (h5_has_attribute(g.get(), L::kEndTime, w)) {
            impl->end_time = h5_read_attribute<double>(g.get(), L::kEndTime, w);
        }
        const auto committed = [&](const char* name, std::uint64_t& out) {
            if (h5_has_attribute(g.get(), name, w)) {
                out = h5_read_attribute<std::uint64_t>(g.get(), name, w);
            }
        };
        committed(L::kEventCount, impl->committed_events);
        committed(L::kFrameCount, impl->committed_frames);
        committed(L::kLedgerCount, impl->committed_ledger);
    }
    impl->open_events();
    impl->open_frames_and_ledger();
    return RunFileReader(std::move(impl));
}

const RunMeta& RunFileReader::meta() const noexcept {
    return m_impl->meta;
}
bool RunFileReader::complete() const noexcept {
    return m_impl->complete;
}
double RunFileReader::end_time() const noexcept {
    return m_impl->end_time;
}
const std::filesystem::path& RunFileReader::path() const noexcept {
    return m_impl->file_path;
}
std::uint64_t RunFileReader::event_count() const noexcept {
    return m_impl->count;
}
bool RunFileReader::has_ids() const noexcept {
    return m_impl->ids.valid();
}
std::uint64_t RunFileReader::index_stride() const noexcept {
    return m_impl->stride;
}
std::uint64_t RunFileReader::chunk_rows() const noexcept {
    return m_impl->time.chunk_rows();
}
std::uint64_t RunFileReader::frame_count() const noexcept {
    return m_impl->frames;
}

std::uint64_t RunFileReader::first_row_at_or_after(double t) const {
    h5_quiet_errors(); // per thread (HDF5 is built thread-safe)
    const Impl& s = *m_impl;
    // Last index entry with time < t: the answer lies after its row.
    const auto it = std::lower_bound(s.index_time.begin(), s.index_time.end(), t);
    const auto entry = static_cast<std::size_t>(it - s.index_time.begin());
    std::uint64_t row = entry == 0 ? 0 : s.index_row[entry - 1];
    const std::size_t block = static_cast<std::size_t>(std::min<std::uint64_t>(s.stride, 65536));
    bool first = true;
    while (row < s.count) {
        const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(block, s.count - row));
        s.r_time.resize(n);
        s.time.read(row, n, H5T_NATIVE_DOUBLE, s.r_time.data());
        s.checks.check_times(s.r_time.data(), n, row);
        if (first && entry > 0 && s.r_time[0] != s.index_time[entry - 1]) {
            throw SchemaMismatch(fmt::format(
                "file {}: /events/index_time entry {} is {} s but /events/time row {} is {} s; "
                "allowed: equal (the file is corrupt)",
                s.path, entry - 1, s.index_time[entry - 1], row, s.r_time[0]));
        }
        first = false;
        const auto hit = std::lower_bound(s.r_time.begin(), s.r_time.end(), t);
        if (hit != s.r_time.end()) {
            return row + static_cast<std::uint64_t>(hit - s.r_time.begin());
        }
        row += n;
    }
    return s.count;
}

void RunFileReader::read_events(std::uint64_t row0, std::size_t count, ColumnSet columns,
                                EventBatch& out) const {
    h5_quiet_errors(); // per thread (HDF5 is built thread-safe)
    const Impl& s = *m_impl;
    out.events.assign(count, CollisionEvent{});
    out.ids.clear();
    if (count == 0) {
        return;
    }
    s.r_time.resize(count);
    s.time.read(row0, count, H5T_NATIVE_DOUBLE, s.r_time.data());
    s.checks.check_times(s.r_time.data(), count, row0);
    for (std::size_t k = 0; k < count; ++k) {
        out.events[k].time = s.r_time[k];
    }
    if ((columns & C::position) != 0) {
        s.r_position.resize(3 * count);
        s.position.read(row0, count, H5T_NATIVE_FLOAT, s.r_position.data());
        for (std::size_t k = 0; k < count; ++k) {
            std::memcpy(out.events[k].position, &s.r_position[3 * k], 3 * sizeof(float));
        }
    }
    if ((columns & C::pair) != 0) {
        s.r_pair.resize(count);
        s.pair.read(row0, count, H5T_NATIVE_UINT8, s.r_pair.data());
        s.checks.check_pairs(s.r_pair.data(), count, row0);
        for (std::size_t k = 0; k < count; ++k) {
            out.events[k].pair = s.r_pair[k];
        }
    }
    if ((columns & C::energy_parts) != 0) {
        s.r_f0.resize(count);
        s.r_f1.resize(count);
        s.r_f2.resize(count);
        s.energy_normal.read(row0, count, H5T_NATIVE_FLOAT, s.r_f0.data());
        s.energy_tangential.read(row0, count, H5T_NATIVE_FLOAT, s.r_f1.data());
        s.energy_rolling.read(row0, count, H5T_NATIVE_FLOAT, s.r_f2.data());
        s.checks.check_parts(s.r_f0.data(), count, row0, L::kEnergyNormal);
        s.checks.check_parts(s.r_f1.data(), count, row0, L::kEnergyTangential);
        s.checks.check_parts(s.r_f2.data(), count, row0, L::kEnergyRolling);
        for (std::size_t k = 0; k < count; ++k) {
            out.events[k].energy_normal = s.r_f0[k];
            out.events[k].energy_tangential = s.r_f1[k];
            out.events[k].energy_rolling = s.r_f2[k];
        }
    } else if ((columns & C::energy) != 0) {
        s.r_f0.resize(count);
        s.energy.read(row0, count, H5T_NATIVE_FLOAT, s.r_f0.data());
        s.checks.check_totals(s.r_f0.data(), count, row0, L::kEnergy);
        for (std::size_t k = 0; k < count; ++k) {
            out.events[k].energy_normal = s.r_f0[k];
        }
    }
    if ((columns & C::impact_speed) != 0) {
        s.r_speed.resize(count);
        s.impact_speed.read(row0, count, H5T_NATIVE_FLOAT, s.r_speed.data());
        s.checks.check_non_negative(s.r_speed.data(), count, row0, L::kImpactSpeed, "m/s");
        for (std::size_t k = 0; k < count; ++k) {
            out.events[k].impact_speed = s.r_speed[k];
        }
    }
    if ((columns & C::kind) != 0) {
        s.r_kind.resize(count);
        s.kind.read(row0, count, H5T_NATIVE_UINT8, s.r_kind.data());
        s.checks.check_kinds(s.r_kind.data(), count, row0);
        for (std::size_t k = 0; k < count; ++k) {
            out.events[k].kind = static_cast<EventKind>(s.r_kind[k]);
        }
    }
    if ((columns & C::ids) != 0 && s.ids.valid()) {
        out.ids.resize(count);
        s.ids.read(row0, count, H5T_NATIVE_UINT32, out.ids.data());
    }
}

namespace {

/// The loop shared by both window readers: from `row` on, reads the time column into `times` in
/// blocks of at most batch_rows and calls deliver(row, rows) for the rows with time < t1, until
/// the first row at or after t1. check(times, rows, row0) validates each block read before it is
/// searched. Returns the number of rows delivered.
template <class Check, class Deliver>
std::uint64_t scan_until(const H5Column& time, std::uint64_t row, std::uint64_t count, double t1,
                         std::size_t batch_rows, std::vector<double>& times, Check check,
                         Deliver deliver) {
    std::uint64_t delivered = 0;
    while (row < count) {
        const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(batch_rows, count - row));
        times.resize(n);
        time.read(row, n, H5T_NATIVE_DOUBLE, times.data());
        check(times.data(), n, row);
        const auto end = static_cast<std::size_t>(std::lower_bound(times.begin(), times.end(), t1) -
                                                  times.begin());
        if (end > 0) {
            deliver(row, end);
            delivered += end;
        }
        if (end < n) {
            break;
        }
        row += n;
    }
    return delivered;
}

} // namespace

void RunFileReader::check_window_args(std::size_t batch_rows) const {
    if (batch_rows == 0) {
        throw ConfigError("",
                          fmt::format("reading {}: batch_rows must be at least 1", m_impl->path));
    }
}

std::uint64_t RunFileReader::for_each_batch(double t0, double t1, std::size_t batch_rows,
                                            const std::function<void(const EventBatch&)>& callback,
                                            ColumnSet columns) const {
    check_window_args(batch_rows);
    if (!(t0 < t1)) {
        return 0;
    }
    const Impl& s = *m_impl;
    EventBatch batch;
    std::vector<double> times;
    // Every block of times is checked before it is searched, and read_events checks every row
    // it delivers.
    return scan_until(
        s.time, first_row_at_or_after(t0), s.count, t1, batch_rows, times,
        [&](const double* t, std::size_t n, std::uint64_t row0) {
            s.checks.check_times(t, n, row0);
        },
        [&](std::uint64_t row, std::size_t rows) {
            read_events(row, rows, columns, batch);
            callback(batch);
        });
}

std::uint64_t RunFileReader::for_each_column_batch(
    double t0, double t1, std::size_t batch_rows,
    const std::function<void(const EventColumnBatch&)>& callback) const {
    return take_column_batches(t0, t1, batch_rows,
                               [&](EventColumnBatch& batch) { callback(batch); });
}

std::uint64_t
RunFileReader::take_column_batches(double t0, double t1, std::size_t batch_rows,
                                   const std::function<void(EventColumnBatch&)>& callback) const {
    check_window_args(batch_rows);
    if (!(t0 < t1)) {
        return 0;
    }
    h5_quiet_errors(); // per thread (HDF5 is built thread-safe)
    const Impl& s = *m_impl;
    EventColumnBatch batch;
    return scan_until(
        s.time, first_row_at_or_after(t0), s.count, t1, batch_rows, batch.time,
        [&](const double* t, std::size_t n, std::uint64_t row0) {
            s.checks.check_times(t, n, row0);
        },
        [&](std::uint64_t row, std::size_t rows) {
            batch.resize(rows); // keeps the times already read
            s.position.read(row, rows, H5T_NATIVE_FLOAT, batch.position.data());
            s.pair.read(row, rows, H5T_NATIVE_UINT8, batch.pair.data());
            s.energy.read(row, rows, H5T_NATIVE_FLOAT, batch.energy.data());
            s.checks.check_pairs(batch.pair.data(), rows, row);
            s.checks.check_totals(batch.energy.data(), rows, row, L::kEnergy);
            callback(batch);
        });
}

void RunFileReader::read_column_rows(std::uint64_t row0, std::size_t count, EventColumnBatch& out,
                                     ColumnReadBuffers& buffers) const {
    h5_quiet_errors(); // per thread (HDF5 is built thread-safe)
    const Impl& s = *m_impl;
    if (row0 + count > s.count) {
        throw IoError(fmt::format("file {}: event rows [{}, {}) requested but the run has {} rows",
                                  s.path, row0, row0 + count, s.count));
    }
    out.resize(count);
    s.time_chunks.read(row0, count, out.time.data(), buffers);
    s.position_chunks.read(row0, count, out.position.data(), buffers);
    s.pair_chunks.read(row0, count, out.pair.data(), buffers);
    s.energy_chunks.read(row0, count, out.energy.data(), buffers);
    EventRowChecks checks = s.checks; // its own copy: the shared one keeps state
    checks.check_times(out.time.data(), count, row0);
    s.checks.check_pairs(out.pair.data(), count, row0);
    s.checks.check_totals(out.energy.data(), count, row0, L::kEnergy);
}

std::vector<double> RunFileReader::frame_times() const {
    h5_quiet_errors(); // per thread (HDF5 is built thread-safe)
    std::vector<double> times(m_impl->frames);
    m_impl->frame_time.read(0, times.size(), H5T_NATIVE_DOUBLE, times.data());
    for (std::size_t k = 0; k < times.size(); ++k) {
        if (!std::isfinite(times[k]) || (k > 0 && !(times[k] >= times[k - 1]))) {
            throw SchemaMismatch(
                fmt::format("file {}: /frames/time row {}: time {} s{}; allowed: "
                            "finite, non-decreasing times (the file is corrupt)",
                            m_impl->path, k, times[k],
                            k > 0 ? fmt::format(" after {} s", times[k - 1]) : std::string()));
        }
    }
    return times;
}

Frame RunFileReader::read_frame(std::uint64_t k) const {
    h5_quiet_errors(); // per thread (HDF5 is built thread-safe)
    const Impl& s = *m_impl;
    if (k >= s.frames) {
        throw IoError(fmt::format("file {}: frame {} requested but the run has {} frames", s.path,
                                  k, s.frames));
    }
    Frame frame;
    const std::size_t values = s.frame_position.row_values();
    frame.position.resize(values);
    frame.velocity.resize(values);
    s.frame_time.read(k, 1, H5T_NATIVE_DOUBLE, &frame.time);
    s.frame_position.read(k, 1, H5T_NATIVE_FLOAT, frame.position.data());
    s.frame_velocity.read(k, 1, H5T_NATIVE_FLOAT, frame.velocity.data());
    return frame;
}

std::vector<LedgerRecord> RunFileReader::ledger() const {
    h5_quiet_errors(); // per thread (HDF5 is built thread-safe)
    const Impl& s = *m_impl;
    std::vector<LedgerRecord> records(s.ledger_rows);
    std::vector<double> column(s.ledger_rows);
    for (std::size_t c = 0; c < kLedgerColumns.size(); ++c) {
        s.ledger_columns[c].read(0, column.size(), H5T_NATIVE_DOUBLE, column.data());
        for (std::size_t r = 0; r < records.size(); ++r) {
            std::memcpy(reinterpret_cast<char*>(&records[r]) + c * sizeof(double), &column[r],
                        sizeof(double));
        }
    }
    return records;
}

} // namespace drumbeat::schema
