#include "drumbeat/analyzer/file_source.hpp"

#include <algorithm>

namespace drumbeat::analyzer {

FileSource FileSource::open(const std::filesystem::path& path) {
    return FileSource(schema::RunFileReader::open(path));
}

FileSource::FileSource(schema::RunFileReader reader)
    : m_reader(std::move(reader)), m_frame_times(m_reader.frame_times()) {
    double start = 0.0;
    bool have_start = false;
    if (!m_frame_times.empty()) {
        start = m_frame_times.front();
        have_start = true;
    }
    if (m_reader.event_count() > 0) {
        schema::EventBatch first;
        m_reader.read_events(0, 1, schema::event_columns::time, first);
        if (!first.empty() && (!have_start || first.events[0].time < start)) {
            start = first.events[0].time;
        }
    }
    m_span.t0 = start;
    m_span.t1 = std::max(start, m_reader.end_time());
}

std::vector<TimeWindow> FileSource::merge(std::vector<TimeWindow> windows) {
    std::sort(windows.begin(), windows.end(),
              [](const TimeWindow& a, const TimeWindow& b) { return a.t0 < b.t0; });
    std::vector<TimeWindow> out;
    for (const auto& w : windows) {
        if (!(w.t1 > w.t0)) {
            continue;
        }
        if (!out.empty() && w.t0 <= out.back().t1) {
            out.back().t1 = std::max(out.back().t1, w.t1);
        } else {
            out.push_back(w);
        }
    }
    return out;
}

std::vector<std::uint64_t> FileSource::frames_in(const std::vector<TimeWindow>& windows) const {
    std::vector<std::uint64_t> out;
    for (const auto& w : merge(windows)) {
        const auto lo = std::lower_bound(m_frame_times.begin(), m_frame_times.end(), w.t0);
        const auto hi = std::lower_bound(lo, m_frame_times.end(), w.t1);
        for (auto it = lo; it != hi; ++it) {
            out.push_back(static_cast<std::uint64_t>(it - m_frame_times.begin()));
        }
    }
    return out;
}

std::uint64_t
FileSource::for_each_event_batch(const std::vector<TimeWindow>& windows,
                                 const std::function<void(const schema::EventBatch&)>& callback,
                                 schema::ColumnSet columns, std::size_t batch_rows) const {
    std::uint64_t delivered = 0;
    for (const auto& w : merge(windows)) {
        delivered += m_reader.for_each_batch(w.t0, w.t1, batch_rows, callback, columns);
    }
    return delivered;
}

std::uint64_t
FileSource::for_each_frame(const std::vector<TimeWindow>& windows,
                           const std::function<void(const schema::Frame&)>& callback) const {
    const auto frames = frames_in(windows);
    for (const auto k : frames) {
        callback(m_reader.read_frame(k));
    }
    return frames.size();
}

ReplayStats FileSource::replay(RegionAccumulator& accumulator, std::size_t batch_rows) const {
    ReplayStats stats;
    const auto& windows = accumulator.windows();
    stats.spans = merge(windows).size();
    stats.frames_read =
        for_each_frame(windows, [&](const schema::Frame& frame) { accumulator.add(frame); });
    for (const auto& w : merge(windows)) {
        stats.events_read += m_reader.for_each_column_batch(
            w.t0, w.t1, batch_rows,
            [&](const schema::EventColumnBatch& batch) { accumulator.add(batch); });
    }
    return stats;
}

} // namespace drumbeat::analyzer
