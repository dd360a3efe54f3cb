#include "drumbeat/analyzer/file_source.hpp"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <exception>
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

/// Hands column batches from one reading thread to one binning thread, in order, at most
/// `depth` ahead; buffers are recycled (swapped), never copied.
class BatchPipe {
public:
    explicit BatchPipe(std::size_t depth) : m_depth(depth) {}

    /// Reading thread: moves `batch`'s contents into the pipe (gets a recycled buffer back);
    /// false once the binning side has stopped.
    bool push(schema::EventColumnBatch& batch) {
        std::unique_lock lock(m_mutex);
        m_space.wait(lock, [&] { return m_full.size() < m_depth || m_stopped; });
        if (m_stopped) {
            return false;
        }
        schema::EventColumnBatch slot;
        if (!m_free.empty()) {
            slot = std::move(m_free.back());
            m_free.pop_back();
        }
        std::swap(slot, batch);
        m_full.push_back(std::move(slot));
        m_ready.notify_one();
        return true;
    }
    /// Reading thread: no more batches (`error` set if reading failed).
    void finish(std::exception_ptr error) {
        const std::lock_guard lock(m_mutex);
        m_done = true;
        m_error = std::move(error);
        m_ready.notify_one();
    }
    /// Binning thread: the next batch into `out` (its old contents recycled); false at the end.
    /// Rethrows the reading thread's error.
    bool pop(schema::EventColumnBatch& out) {
        std::unique_lock lock(m_mutex);
        m_ready.wait(lock, [&] { return !m_full.empty() || m_done; });
        if (m_full.empty()) {
            if (m_error) {
                std::rethrow_exception(m_error);
            }
            return false;
        }
        m_free.push_back(std::move(out));
        out = std::move(m_full.front());
        m_full.pop_front();
        m_space.notify_one();
        return true;
    }
    /// Binning thread: stop the reader (after an error while binning).
    void stop() {
        const std::lock_guard lock(m_mutex);
        m_stopped = true;
        m_space.notify_one();
    }

private:
    std::size_t m_depth;
    std::mutex m_mutex;
    std::condition_variable m_space, m_ready;
    std::deque<schema::EventColumnBatch> m_full;
    std::vector<schema::EventColumnBatch> m_free;
    bool m_done = false;
    bool m_stopped = false;
    std::exception_ptr m_error;
};

/// Thrown inside the reading thread's callback to end the read early.
struct PipeStopped {};

} // namespace

ReplayStats FileSource::replay(RegionAccumulator& accumulator, std::size_t batch_rows,
                               unsigned threads) const {
    if (threads == 0) {
        threads = std::max(1u, std::thread::hardware_concurrency());
    }
    ReplayStats stats;
    const auto& windows = accumulator.windows();
    const auto spans = merge(windows);
    stats.spans = spans.size();
    stats.frames_read =
        for_each_frame(windows, [&](const schema::Frame& frame) { accumulator.add(frame); });
    if (threads < 2) {
        for (const auto& w : spans) {
            stats.events_read += m_reader.for_each_column_batch(
                w.t0, w.t1, batch_rows,
                [&](const schema::EventColumnBatch& batch) { accumulator.add(batch); });
        }
        return stats;
    }
    accumulator.set_threads(threads);
    BatchPipe pipe(2);
    std::thread reader([&] {
        std::exception_ptr error;
        try {
            for (const auto& w : spans) {
                m_reader.take_column_batches(w.t0, w.t1, batch_rows,
                                             [&](schema::EventColumnBatch& batch) {
                                                 if (!pipe.push(batch)) {
                                                     throw PipeStopped{};
                                                 }
                                             });
            }
        } catch (const PipeStopped&) { // NOLINT(bugprone-empty-catch): the binning side stopped
        } catch (...) {
            error = std::current_exception();
        }
        pipe.finish(error);
    });
    try {
        schema::EventColumnBatch batch;
        while (pipe.pop(batch)) {
            accumulator.add(batch);
            stats.events_read += batch.size();
        }
    } catch (...) {
        pipe.stop();
        reader.join();
        throw;
    }
    reader.join();
    return stats;
}

} // namespace drumbeat::analyzer
