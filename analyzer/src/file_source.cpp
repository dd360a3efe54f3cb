#include "drumbeat/analyzer/file_source.hpp"

#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <fmt/format.h>
#include <mutex>
#include <thread>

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

namespace {

/// Rows [begin, end) of one batch.
struct RowRange {
    std::uint64_t begin;
    std::uint64_t end;
};

/// The batches of the spans: rows [first row at or after t0, first row at or after t1) of each,
/// cut at multiples of `step` rows (whole chunks when step is a multiple of the chunk rows).
std::vector<RowRange> batches_of(const schema::RunFileReader& reader,
                                 const std::vector<TimeWindow>& spans, std::uint64_t step) {
    std::vector<RowRange> out;
    for (const auto& w : spans) {
        const std::uint64_t begin = reader.first_row_at_or_after(w.t0);
        const std::uint64_t end = std::max(begin, reader.first_row_at_or_after(w.t1));
        for (std::uint64_t row = begin; row < end;) {
            const std::uint64_t next = std::min(end, (row / step + 1) * step);
            out.push_back({row, next});
            row = next;
        }
    }
    return out;
}

/// The first time of a batch must not precede the last of the batch before it when the two
/// are consecutive rows (read_column_rows checks the order inside a batch).
void check_follows(const schema::RunFileReader& reader, const RowRange& previous,
                   double previous_last, const RowRange& range, double first) {
    if (previous.end == range.begin && !(first >= previous_last)) {
        throw SchemaMismatch(fmt::format(
            "file {}: /events/time row {}: time {} s is before row {} ({} s); allowed: "
            "non-decreasing times (the file is corrupt)",
            reader.path().string(), range.begin, first, range.begin - 1, previous_last));
    }
}

/// Batches read by `readers` threads at once (each decodes its own chunks), handed to one
/// binning thread in row order, at most `depth` batches read ahead.
class OrderedBatches {
public:
    OrderedBatches(const schema::RunFileReader& reader, std::vector<RowRange> ranges,
                   std::size_t depth)
        : m_reader(reader), m_ranges(std::move(ranges)), m_slots(depth) {}

    /// One reading thread: claims the next batch, reads it into its slot, until the end.
    void read_loop() {
        schema::ColumnReadBuffers buffers;
        for (;;) {
            std::size_t k = 0;
            {
                std::unique_lock lock(m_mutex);
                if (m_next >= m_ranges.size() || m_stopped) {
                    return;
                }
                k = m_next++;
                m_space.wait(lock, [&] { return k < m_consumed + m_slots.size() || m_stopped; });
                if (m_stopped) {
                    return;
                }
            }
            Slot& slot = m_slots[k % m_slots.size()];
            try {
                const RowRange& r = m_ranges[k];
                m_reader.read_column_rows(r.begin, static_cast<std::size_t>(r.end - r.begin),
                                          slot.batch, buffers);
            } catch (...) {
                slot.error = std::current_exception();
            }
            const std::lock_guard lock(m_mutex);
            slot.ready = k + 1;
            m_ready.notify_all();
        }
    }
    /// The binning thread: calls bin(batch) for every batch in row order; rethrows a reading
    /// error when its batch's turn comes.
    template <class Bin>
    void bin_all(Bin bin) {
        double last = 0.0;
        for (std::size_t k = 0; k < m_ranges.size(); ++k) {
            Slot& slot = m_slots[k % m_slots.size()];
            {
                std::unique_lock lock(m_mutex);
                m_ready.wait(lock, [&] { return slot.ready == k + 1; });
            }
            if (slot.error) {
                std::rethrow_exception(slot.error);
            }
            if (k > 0) {
                check_follows(m_reader, m_ranges[k - 1], last, m_ranges[k], slot.batch.time[0]);
            }
            last = slot.batch.time.back();
            bin(slot.batch);
            const std::lock_guard lock(m_mutex);
            m_consumed = k + 1;
            m_space.notify_all();
        }
    }
    /// Stops the reading threads (after an error while binning).
    void stop() {
        const std::lock_guard lock(m_mutex);
        m_stopped = true;
        m_space.notify_all();
    }

private:
    struct Slot {
        schema::EventColumnBatch batch;
        std::exception_ptr error;
        std::size_t ready = 0; ///< batch index + 1 once read into this slot
    };
    const schema::RunFileReader& m_reader;
    std::vector<RowRange> m_ranges;
    std::vector<Slot> m_slots;
    std::mutex m_mutex;
    std::condition_variable m_space, m_ready;
    std::size_t m_next = 0;
    std::size_t m_consumed = 0;
    bool m_stopped = false;
};

} // namespace

ReplayStats FileSource::replay(RegionAccumulator& accumulator, std::size_t batch_rows,
                               unsigned threads) const {
    if (threads == 0) {
        threads = std::max(1u, std::thread::hardware_concurrency());
    }
    if (batch_rows == 0) {
        throw ConfigError("", fmt::format("replay of {}: batch_rows must be at least 1",
                                          m_reader.path().string()));
    }
    ReplayStats stats;
    const auto& windows = accumulator.windows();
    const auto spans = merge(windows);
    stats.spans = spans.size();
    stats.frames_read =
        for_each_frame(windows, [&](const schema::Frame& frame) { accumulator.add(frame); });
    const std::uint64_t chunk = std::max<std::uint64_t>(1, m_reader.chunk_rows());
    const std::uint64_t step = batch_rows >= chunk ? batch_rows / chunk * chunk : batch_rows;
    auto ranges = batches_of(m_reader, spans, step);
    for (const auto& r : ranges) {
        stats.events_read += r.end - r.begin;
    }
    if (threads < 2) {
        schema::ColumnReadBuffers buffers;
        schema::EventColumnBatch batch;
        double last = 0.0;
        for (std::size_t k = 0; k < ranges.size(); ++k) {
            m_reader.read_column_rows(ranges[k].begin,
                                      static_cast<std::size_t>(ranges[k].end - ranges[k].begin),
                                      batch, buffers);
            if (k > 0) {
                check_follows(m_reader, ranges[k - 1], last, ranges[k], batch.time[0]);
            }
            last = batch.time.back();
            accumulator.add(batch);
        }
        return stats;
    }
    accumulator.set_threads(threads);
    OrderedBatches pipe(m_reader, std::move(ranges), 2 * static_cast<std::size_t>(threads));
    std::vector<std::thread> readers;
    for (unsigned t = 0; t < threads; ++t) {
        readers.emplace_back([&] { pipe.read_loop(); });
    }
    try {
        pipe.bin_all([&](const schema::EventColumnBatch& batch) { accumulator.add(batch); });
    } catch (...) {
        pipe.stop();
        for (auto& r : readers) {
            r.join();
        }
        throw;
    }
    for (auto& r : readers) {
        r.join();
    }
    return stats;
}

} // namespace drumbeat::analyzer
