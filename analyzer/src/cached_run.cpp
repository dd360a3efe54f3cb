#include "drumbeat/analyzer/cached_run.hpp"

#include "drumbeat/analyzer/file_source.hpp"
#include "drumbeat/schema/error.hpp"
#include "worker_threads.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <limits>
#include <thread>

namespace drumbeat::analyzer {

CachedRun CachedRun::load(const std::filesystem::path& path, std::size_t sort_rows) {
    const FileSource src = FileSource::open(path);
    const schema::RunFileReader& reader = src.reader();
    CachedRun run;
    run.m_path = path;
    run.m_meta = src.meta();
    run.m_complete = reader.complete();
    run.m_end_time = reader.end_time();
    run.m_span = src.span();
    const std::uint64_t n = reader.event_count();
    run.m_time.reserve(n);
    run.m_position.reserve(3 * n);
    run.m_pair.reserve(n);
    run.m_energy.reserve(n);
    run.m_time.resize(n);
    run.m_position.resize(3 * n);
    run.m_pair.resize(n);
    run.m_energy.resize(n);
    // Whole chunks read straight into the columns, checked as the file replay checks them.
    schema::ColumnReadBuffers buffers;
    schema::EventColumnBatch batch;
    constexpr std::size_t kRows = FileSource::kDefaultBatchRows;
    for (std::uint64_t row = 0; row < n; row += kRows) {
        const auto count = static_cast<std::size_t>(std::min<std::uint64_t>(kRows, n - row));
        reader.read_column_rows(row, count, batch, buffers);
        if (row > 0 && !(batch.time[0] >= run.m_time[row - 1])) {
            throw SchemaMismatch(fmt::format(
                "file {}: /events/time row {}: time {} s is before row {} ({} s); allowed: "
                "non-decreasing times (the file is corrupt)",
                path.string(), row, batch.time[0], row - 1, run.m_time[row - 1]));
        }
        std::copy(batch.time.begin(), batch.time.end(), run.m_time.begin() + row);
        std::copy(batch.position.begin(), batch.position.end(), run.m_position.begin() + 3 * row);
        std::copy(batch.pair.begin(), batch.pair.end(), run.m_pair.begin() + row);
        std::copy(batch.energy.begin(), batch.energy.end(), run.m_energy.begin() + row);
    }
    run.group_events(sort_rows);
    const std::uint64_t frames = reader.frame_count();
    run.m_frames.reserve(frames);
    for (std::uint64_t k = 0; k < frames; ++k) {
        run.m_frames.push_back(reader.read_frame(k));
    }
    return run;
}

void CachedRun::group_events(std::size_t sort_rows) {
    const std::size_t n = m_time.size();
    if (n > std::numeric_limits<std::uint32_t>::max()) {
        return; // replay() takes the RegionAccumulator path
    }
    // A stable counting sort by pair type: each group keeps file (time) order.
    m_group_begin.fill(0);
    for (const std::uint8_t p : m_pair) {
        ++m_group_begin[std::size_t{p} + 1];
    }
    for (std::size_t p = 1; p < m_group_begin.size(); ++p) {
        m_group_begin[p] += m_group_begin[p - 1];
    }
    std::array<std::size_t, 257> at = m_group_begin;
    m_group_row.resize(n);
    m_group_energy.resize(n);
    for (std::size_t r = 0; r < n; ++r) {
        const std::size_t k = at[m_pair[r]]++;
        m_group_row[k] = static_cast<std::uint32_t>(r);
        m_group_energy[k] = m_energy[r];
    }
    m_buckets = PositionBuckets(m_position.data(), m_group_row.data(), n);
    m_grouped = true;
    sort_blocks(sort_rows);
}

void CachedRun::sort_blocks(std::size_t sort_rows) {
    const std::size_t n = m_group_row.size();
    m_sort_rows = sort_rows;
    m_block_rows.clear();
    if (sort_rows == 0 || n < sort_rows) {
        return;
    }
    m_block_rows.assign(n / sort_rows, {0u, 0u});
    // The whole blocks inside one pair type's rows.
    std::vector<std::size_t> blocks;
    for (std::size_t b = 0; b < m_block_rows.size(); ++b) {
        const std::size_t lo = b * sort_rows;
        const auto group = static_cast<std::size_t>(
            std::upper_bound(m_group_begin.begin(), m_group_begin.end(), lo) -
            m_group_begin.begin() - 1);
        if (lo + sort_rows <= m_group_begin[group + 1]) {
            blocks.push_back(b);
        }
    }
    struct Buffers {
        std::vector<std::uint32_t> order;
        std::vector<std::uint32_t> row;
        std::vector<float> energy;
        PositionBuckets::Scratch scratch;
    };
    const auto sort_one = [&](std::size_t b, Buffers& buf) {
        const std::size_t lo = b * sort_rows;
        const auto at = static_cast<std::ptrdiff_t>(lo);
        const auto end = static_cast<std::ptrdiff_t>(lo + sort_rows);
        // Rows ascend in the block (grouped in file order) until it is reordered.
        m_block_rows[b] = {m_group_row[lo], m_group_row[lo + sort_rows - 1] + 1};
        m_buckets.spatial_order(lo, sort_rows, buf.order, buf.scratch);
        buf.row.assign(m_group_row.begin() + at, m_group_row.begin() + end);
        buf.energy.assign(m_group_energy.begin() + at, m_group_energy.begin() + end);
        for (std::size_t k = 0; k < sort_rows; ++k) {
            m_group_row[lo + k] = buf.row[buf.order[k]];
            m_group_energy[lo + k] = buf.energy[buf.order[k]];
        }
        m_buckets.permute(lo, buf.order.data(), sort_rows, buf.scratch);
    };
    const std::size_t workers =
        std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, blocks.size());
    const auto work = [&](std::size_t t) {
        Buffers buf;
        for (std::size_t i = t; i < blocks.size(); i += workers) {
            sort_one(blocks[i], buf);
        }
    };
    run_workers(workers, work);
}

std::size_t CachedRun::bytes_needed(const std::filesystem::path& path) {
    const auto reader = schema::RunFileReader::open(path);
    const schema::RunMeta& meta = reader.meta();
    const std::size_t particles = meta.particles.size();
    const auto events = static_cast<std::size_t>(reader.event_count());
    return events * (sizeof(double) + 3 * sizeof(float) + 1 + sizeof(float)) +
           events * (sizeof(std::uint32_t) + sizeof(float)) + PositionBuckets::bytes_for(events) +
           events / kSortRows * 2 * sizeof(std::uint32_t) +
           static_cast<std::size_t>(reader.frame_count()) *
               (sizeof(schema::Frame) + 6 * particles * sizeof(float)) +
           meta.scene_json.size() + particles * (1 + sizeof(float)) + sizeof(CachedRun);
}

std::size_t CachedRun::bytes() const noexcept {
    std::size_t b = m_time.size() * sizeof(double) + m_position.size() * sizeof(float) +
                    m_pair.size() + m_energy.size() * sizeof(float) + m_buckets.bytes() +
                    m_group_row.size() * sizeof(std::uint32_t) +
                    m_group_energy.size() * sizeof(float) +
                    m_block_rows.size() * sizeof(m_block_rows[0]);
    for (const auto& f : m_frames) {
        b += sizeof(schema::Frame) + (f.position.size() + f.velocity.size()) * sizeof(float);
    }
    b += m_meta.scene_json.size() + m_meta.particles.size() * (1 + sizeof(float));
    return b + sizeof(CachedRun);
}

std::vector<std::size_t> CachedRun::frames_in(const std::vector<TimeWindow>& windows) const {
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k < m_frames.size(); ++k) {
        const double t = m_frames[k].time;
        if (std::any_of(windows.begin(), windows.end(),
                        [t](const TimeWindow& w) { return w.contains(t); })) {
            out.push_back(k);
        }
    }
    return out;
}

std::vector<CachedBinner::Range> CachedRun::pieces(const TimeWindow& w,
                                                   const std::array<std::uint8_t, 256>& selected,
                                                   std::size_t cells,
                                                   std::size_t block_rows) const {
    std::vector<CachedBinner::Range> out;
    const bool cut = CachedBinner::cut_blocks(cells, block_rows);
    // The window's rows in the columns: [r0, r1).
    const auto t_lo = std::lower_bound(m_time.begin(), m_time.end(), w.t0);
    const auto r0 = static_cast<std::uint32_t>(t_lo - m_time.begin());
    const auto r1 =
        static_cast<std::uint32_t>(std::lower_bound(t_lo, m_time.end(), w.t1) - m_time.begin());
    const auto add = [&](CachedBinner::Range r) {
        // Without the cuts, consecutive whole ranges are one piece, as one group was.
        if (!cut && !r.filtered && !out.empty() && !out.back().filtered &&
            out.back().spatial == r.spatial && out.back().hi == r.lo) {
            out.back().hi = r.hi;
        } else {
            out.push_back(r);
        }
    };
    for (std::size_t p = 0; p < 256; ++p) {
        const std::size_t end = m_group_begin[p + 1];
        if (selected[p] == 0) {
            continue;
        }
        for (std::size_t x = m_group_begin[p]; x < end;) {
            if (sorted_at(x)) { // a block in spatial order: whole, cut by the window, or neither
                const auto [first, last] = m_block_rows[x / m_sort_rows];
                const std::size_t y = x + m_sort_rows;
                const bool whole = r0 <= first && last <= r1;
                if (whole || (first < r1 && r0 < last)) {
                    for (std::size_t u = x; u < y;) {
                        const std::size_t v =
                            cut ? std::min(y, (u / block_rows + 1) * block_rows) : y;
                        add({u, v, !whole, true, r0, r1});
                        u = v;
                    }
                }
                x = y;
                continue;
            }
            // Rows in file order up to the next block in spatial order: the window's part of
            // them by binary search on the row, cut at the multiples of block_rows.
            std::size_t y = x;
            while (y < end && (y == x || !sorted_at(y))) {
                y = m_sort_rows > 0 ? std::min(end, (y / m_sort_rows + 1) * m_sort_rows) : end;
            }
            const auto row_lo = m_group_row.begin() + static_cast<std::ptrdiff_t>(x);
            const auto row_hi = m_group_row.begin() + static_cast<std::ptrdiff_t>(y);
            const auto a_it = std::lower_bound(row_lo, row_hi, r0);
            const auto a = static_cast<std::size_t>(a_it - m_group_row.begin());
            const auto b =
                static_cast<std::size_t>(std::lower_bound(a_it, row_hi, r1) - m_group_row.begin());
            for (std::size_t u = a; u < b;) {
                const std::size_t v = cut ? std::min(b, (u / block_rows + 1) * block_rows) : b;
                add({u, v});
                u = v;
            }
            x = y;
        }
    }
    return out;
}

std::uint64_t CachedRun::replay_cartesian(RegionAccumulator& accumulator, unsigned threads,
                                          std::size_t block_rows) const {
    const std::vector<Grid>& grids = accumulator.grids();
    const std::vector<TimeWindow>& windows = accumulator.windows();
    const CachedRows rows{m_position.data(), m_group_row.data(), m_buckets.buckets(),
                          m_group_energy.data()};
    std::vector<double> energy;
    std::vector<std::uint64_t> events;
    for (std::size_t g = 0; g < grids.size(); ++g) {
        const CachedBinner binner(grids[g], m_buckets.lookup(grids[g]));
        const auto cells = static_cast<std::size_t>(grids[g].cell_count());
        for (std::size_t w = 0; w < windows.size(); ++w) {
            binner.bin(rows, pieces(windows[w], accumulator.selected_pairs(), cells, block_rows),
                       threads, energy, events);
            accumulator.add_cell_sums(g, w, energy, events);
        }
    }
    std::uint64_t delivered = 0;
    for (const TimeWindow& span : FileSource::merge(windows)) {
        const auto lo = std::lower_bound(m_time.begin(), m_time.end(), span.t0);
        delivered += static_cast<std::uint64_t>(std::lower_bound(lo, m_time.end(), span.t1) - lo);
    }
    accumulator.add_seen(delivered);
    return delivered;
}

std::uint64_t CachedRun::replay(RegionAccumulator& accumulator, std::size_t batch_rows,
                                unsigned threads, std::size_t block_rows) const {
    if (threads == 0) {
        threads = std::max(1u, std::thread::hardware_concurrency());
    }
    const auto& grids = accumulator.grids();
    if (m_grouped && std::all_of(grids.begin(), grids.end(), [](const Grid& g) {
            return g.kind() == GridKind::cartesian && g.cell_count() < PositionBuckets::kMaxCells;
        })) {
        const std::uint64_t delivered = replay_cartesian(accumulator, threads, block_rows);
        for (const std::size_t k : frames_in(accumulator.windows())) {
            accumulator.add(m_frames[k]);
        }
        return delivered;
    }
    accumulator.set_threads(threads);
    batch_rows = std::max<std::size_t>(batch_rows, 1);
    std::uint64_t delivered = 0;
    for (const TimeWindow& span : FileSource::merge(accumulator.windows())) {
        const auto lo = static_cast<std::size_t>(
            std::lower_bound(m_time.begin(), m_time.end(), span.t0) - m_time.begin());
        const auto hi = static_cast<std::size_t>(
            std::lower_bound(m_time.begin() + static_cast<std::ptrdiff_t>(lo), m_time.end(),
                             span.t1) -
            m_time.begin());
        for (std::size_t r0 = lo; r0 < hi; r0 += batch_rows) {
            const std::size_t r1 = std::min(hi, r0 + batch_rows);
            accumulator.add(EventColumnView{&m_time[r0], &m_position[3 * r0], &m_pair[r0],
                                            &m_energy[r0], r1 - r0});
            delivered += r1 - r0;
        }
    }
    for (const std::size_t k : frames_in(accumulator.windows())) {
        accumulator.add(m_frames[k]);
    }
    return delivered;
}

} // namespace drumbeat::analyzer
