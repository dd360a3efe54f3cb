#include "drumbeat/recorder/file_sink.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/xdmf_writer.hpp"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <fmt/format.h>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace drumbeat::recorder {

namespace {

using Clock = std::chrono::steady_clock;

/// One unit of work for the writer thread.
struct Item {
    enum class Kind : std::uint8_t {
        events,
        frame,
        ledger,
        flush,
        checkpoint,
        checkpoint_begin,
        checkpoint_array
    };
    Kind kind = Kind::events;
    schema::EventBatch batch;
    schema::Frame frame;
    schema::LedgerRecord row{};
    schema::Checkpoint checkpoint;
    schema::CheckpointArray array; ///< checkpoint_array: one array of a begun checkpoint
    std::uint64_t flush_ticket = 0;
    std::size_t bytes = 0;
};

std::size_t batch_bytes(const schema::EventBatch& b) {
    return b.events.size() * sizeof(schema::CollisionEvent) +
           b.ids.size() * sizeof(schema::EventIds);
}

} // namespace

struct FileSink::Impl {
    enum class State : std::uint8_t { created, running, ended };

    std::filesystem::path path;
    FileSinkOptions options;

    // Producer-side state (only the producer thread touches it).
    State state = State::created;
    double last_event_time = -std::numeric_limits<double>::infinity();
    double last_frame_time = -std::numeric_limits<double>::infinity();
    std::optional<bool> has_ids;
    std::size_t particles = 0;
    std::uint64_t events_accepted = 0;
    double wait_seconds = 0;
    std::uint64_t flush_tickets = 0;

    // Shared between producer and writer, guarded by `mutex`.
    std::mutex mutex;
    std::condition_variable cv_work;  ///< the writer waits for items or stop
    std::condition_variable cv_space; ///< the producer waits for space or a flush
    std::deque<Item> queue;
    std::size_t queued_bytes = 0; ///< of items queued or being written
    std::vector<schema::EventBatch> free_batches;
    std::vector<schema::Frame> free_frames;
    std::uint64_t flush_done = 0;
    bool stop = false;
    RunStatus end_status;
    std::atomic<bool> failed{false};
    std::string error;

    // Writer-thread state.
    std::optional<schema::RunFileWriter> writer;
    std::thread thread;
    std::vector<double> frame_times;
    double written_event_time = 0;
    std::uint64_t flush_number = 0;
    Clock::time_point last_flush;
    Clock::time_point last_xdmf;
    std::size_t xdmf_frames = 0;
    bool dirty = false;
    schema::Checkpoint open_checkpoint; ///< begun (Item::Kind::checkpoint_begin), not committed
    bool checkpoint_open = false;

    [[nodiscard]] std::string where() const { return "file sink " + path.string(); }

    void require(State s, const char* operation) const {
        if (state != s) {
            static constexpr const char* names[] = {"before begin_run", "during the run",
                                                    "after end_run"};
            throw InternalError(fmt::format("{}: {} called {}; allowed only {}", where(), operation,
                                            names[static_cast<int>(state)],
                                            names[static_cast<int>(s)]));
        }
    }

    void throw_if_failed() {
        if (failed.load(std::memory_order_acquire)) {
            std::lock_guard lock(mutex);
            throw IoError(fmt::format("{}: the writer thread failed: {}; the file is not complete "
                                      "(/meta complete = 0)",
                                      where(), error));
        }
    }

    /// Queues `item`, waiting while the queue is over budget (backpressure, never a drop).
    void push(Item item) {
        std::unique_lock lock(mutex);
        const auto over = [&] {
            return queued_bytes > 0 && queued_bytes + item.bytes > options.queue_bytes;
        };
        if (over() && !failed) {
            const auto t0 = Clock::now();
            cv_space.wait(lock, [&] { return !over() || failed.load(); });
            wait_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
        }
        if (failed) {
            lock.unlock();
            throw_if_failed();
        }
        queued_bytes += item.bytes;
        queue.push_back(std::move(item));
        lock.unlock();
        cv_work.notify_one();
    }

    void fail(const std::string& message) {
        {
            std::lock_guard lock(mutex);
            if (!failed) {
                error = message;
            }
            failed = true;
            queue.clear();
            queued_bytes = 0;
        }
        cv_space.notify_all();
    }

    void do_flush() {
        writer->flush();
        dirty = false;
        last_flush = Clock::now();
        ++flush_number;
        const auto refresh = options.xdmf_refresh_interval;
        if (options.write_xdmf && refresh.count() > 0 && frame_times.size() > xdmf_frames &&
            last_flush - last_xdmf >= refresh) {
            write_xdmf();
        }
        if (options.on_flush) {
            options.on_flush({writer->event_count(), writer->frame_count(), writer->ledger_count(),
                              written_event_time, flush_number});
        }
    }

    void write_xdmf() {
        schema::XdmfWriter::write(xdmf_path(), path.filename().string(), particles, frame_times);
        xdmf_frames = frame_times.size();
        last_xdmf = Clock::now();
    }

    [[nodiscard]] std::filesystem::path xdmf_path() const {
        std::filesystem::path p = path;
        p.replace_extension(".xmf");
        return p;
    }

    void process(Item& item) {
        switch (item.kind) {
        case Item::Kind::events:
            writer->append_events(item.batch);
            written_event_time = item.batch.events.back().time;
            dirty = true;
            break;
        case Item::Kind::frame:
            writer->append_frame(item.frame);
            frame_times.push_back(item.frame.time);
            dirty = true;
            break;
        case Item::Kind::ledger:
            writer->append_ledger(item.row);
            dirty = true;
            break;
        case Item::Kind::flush:
            do_flush();
            break;
        case Item::Kind::checkpoint:
            if (checkpoint_open) { // (begun: its slot's sequence and the file's writer)
                item.checkpoint.sequence = open_checkpoint.sequence;
                item.checkpoint.writer = std::move(open_checkpoint.writer);
                checkpoint_open = false;
            }
            writer->write_checkpoint(item.checkpoint); // flushes first
            dirty = false;
            last_flush = Clock::now();
            break;
        case Item::Kind::checkpoint_begin:
            open_checkpoint = schema::Checkpoint();
            writer->begin_checkpoint(open_checkpoint); // flushes first
            checkpoint_open = true;
            dirty = false;
            break;
        case Item::Kind::checkpoint_array:
            if (!checkpoint_open) {
                throw InternalError("file sink: a checkpoint array with no checkpoint begun");
            }
            open_checkpoint.arrays.push_back(std::move(item.array));
            open_checkpoint.drain();
            break;
        }
    }

    /// Returns the item's buffers to the pools and its bytes to the budget.
    void retire(Item& item) {
        {
            std::lock_guard lock(mutex);
            queued_bytes -= std::min(queued_bytes, item.bytes);
            if (item.kind == Item::Kind::events) {
                free_batches.push_back(std::move(item.batch));
            } else if (item.kind == Item::Kind::frame) {
                free_frames.push_back(std::move(item.frame));
            } else if (item.kind == Item::Kind::flush || item.kind == Item::Kind::checkpoint) {
                flush_done = std::max(flush_done, item.flush_ticket);
            }
        }
        cv_space.notify_all();
    }

    void finish(const RunStatus& status) {
        if (!status.complete && !status.reason.empty()) {
            writer->set_stop_reason(status.reason); // /meta stop_reason, flushed just below
        }
        // Flush first: a full disk shows here, before complete = 1 is ever set.
        writer->flush();
        if (status.complete) {
            if (status.end_time > 0) {
                writer->close(status.end_time);
            } else {
                writer->close();
            }
        }
        writer.reset(); // not complete: the destructor closes with complete = 0
        if (options.write_xdmf) {
            write_xdmf();
        }
    }

    void run() {
        last_flush = Clock::now();
        last_xdmf = last_flush;
        std::deque<Item> work;
        try {
            for (;;) {
                bool stopping = false;
                RunStatus status;
                {
                    std::unique_lock lock(mutex);
                    const auto ready = [&] { return !queue.empty() || stop; };
                    if (dirty) {
                        cv_work.wait_until(lock, last_flush + options.flush_interval, ready);
                    } else {
                        cv_work.wait(lock, ready);
                    }
                    work.swap(queue);
                    stopping = stop && work.empty();
                    status = end_status;
                }
                if (stopping) {
                    finish(status);
                    return;
                }
                if (work.empty() && dirty) { // idle past the interval with unflushed data
                    do_flush();
                }
                while (!work.empty()) {
                    process(work.front());
                    retire(work.front());
                    work.pop_front();
                    if (dirty && Clock::now() - last_flush >= options.flush_interval) {
                        do_flush();
                    }
                }
            }
        } catch (const std::exception& e) {
            fail(e.what());
        } catch (...) {
            fail("unknown exception");
        }
        writer.reset(); // closes with complete = 0 as far as the file allows, swallowing errors
    }
};

FileSink::FileSink(std::filesystem::path path, FileSinkOptions options)
    : m_impl(std::make_unique<Impl>()) {
    if (options.flush_interval.count() <= 0) {
        throw ConfigError("", fmt::format("file sink {}: flush_interval is {} ms; allowed: > 0",
                                          path.string(), options.flush_interval.count()));
    }
    if (options.queue_bytes == 0) {
        throw ConfigError(
            "", fmt::format("file sink {}: queue_bytes is 0; allowed: >= 1", path.string()));
    }
    m_impl->path = std::move(path);
    m_impl->options = std::move(options);
}

FileSink::~FileSink() {
    if (m_impl && m_impl->state == Impl::State::running) {
        try {
            RunStatus status;
            status.complete = false;
            status.reason = "FileSink destroyed without end_run";
            end_run(status);
        } catch (...) { // NOLINT(bugprone-empty-catch): a destructor cannot report
        }
    }
}

void FileSink::begin_run(const schema::RunMeta& meta) {
    Impl& s = *m_impl;
    s.require(Impl::State::created, "begin_run");
    s.writer.emplace(schema::RunFileWriter::create(s.path, meta, s.options.writer));
    for (const auto& [name, value] : s.options.meta_strings) {
        s.writer->set_meta_string(name, value);
    }
    for (const auto& [name, value] : s.options.meta_numbers) {
        s.writer->set_meta_number(name, value);
    }
    s.particles = meta.particles.size();
    s.state = Impl::State::running;
    s.thread = std::thread([&s] { s.run(); });
}

void FileSink::resume_run(const schema::Checkpoint& checkpoint, std::size_t particles,
                          const std::string& scene_json) {
    Impl& s = *m_impl;
    s.require(Impl::State::created, "resume_run");
    {
        // The frames kept, for RUN.xmf (read before the file is opened for writing).
        const auto reader = schema::RunFileReader::open(s.path);
        s.frame_times = reader.frame_times();
        s.frame_times.resize(std::min<std::size_t>(s.frame_times.size(), checkpoint.frame_count));
    }
    s.writer.emplace(schema::RunFileWriter::resume(s.path, checkpoint, s.options.writer));
    if (!scene_json.empty()) {
        s.writer->set_scene_json(scene_json);
    }
    s.particles = particles;
    s.state = Impl::State::running;
    s.thread = std::thread([&s] { s.run(); });
}

void FileSink::begin_checkpoint(schema::Checkpoint& checkpoint) {
    Impl& s = *m_impl;
    s.require(Impl::State::running, "begin_checkpoint");
    s.throw_if_failed();
    Item item;
    item.kind = Item::Kind::checkpoint_begin;
    s.push(std::move(item));
    checkpoint.writer = [&s](schema::CheckpointArray&& a) {
        s.throw_if_failed();
        Item array;
        array.kind = Item::Kind::checkpoint_array;
        array.bytes = a.bytes.size();
        array.array = std::move(a);
        s.push(std::move(array));
    };
}

void FileSink::write_checkpoint(schema::Checkpoint checkpoint) {
    Impl& s = *m_impl;
    s.require(Impl::State::running, "write_checkpoint");
    s.throw_if_failed();
    checkpoint.writer = nullptr; // (a begun checkpoint's writer is the writer thread's)
    Item item;
    item.kind = Item::Kind::checkpoint;
    for (const auto& a : checkpoint.arrays) {
        item.bytes += a.bytes.size();
    }
    item.checkpoint = std::move(checkpoint);
    item.flush_ticket = ++s.flush_tickets;
    s.push(std::move(item));
    {
        std::unique_lock lock(s.mutex);
        s.cv_space.wait(lock, [&] { return s.flush_done >= s.flush_tickets || s.failed.load(); });
    }
    s.throw_if_failed();
}

void FileSink::write_events(const schema::EventBatch& batch) {
    Impl& s = *m_impl;
    s.require(Impl::State::running, "write_events");
    s.throw_if_failed();
    batch.validate();
    if (batch.empty()) {
        return;
    }
    if (!(batch.events.front().time >= s.last_event_time)) {
        throw SchemaMismatch(fmt::format("{}: batch starts at t = {} s, before the previous batch "
                                         "ended (t = {} s); batches must be in time order",
                                         s.where(), batch.events.front().time, s.last_event_time));
    }
    if (s.has_ids && *s.has_ids != batch.has_ids()) {
        throw SchemaMismatch(fmt::format("{}: a batch {} particle ids after batches {} them; "
                                         "every batch of a run must agree",
                                         s.where(), batch.has_ids() ? "with" : "without",
                                         *s.has_ids ? "with" : "without"));
    }
    s.has_ids = batch.has_ids();
    s.last_event_time = batch.events.back().time;

    Item item;
    {
        std::lock_guard lock(s.mutex);
        if (!s.free_batches.empty()) {
            item.batch = std::move(s.free_batches.back());
            s.free_batches.pop_back();
        }
    }
    item.batch.events.assign(batch.events.begin(), batch.events.end());
    item.batch.ids.assign(batch.ids.begin(), batch.ids.end());
    item.bytes = batch_bytes(batch);
    s.events_accepted += batch.size();
    s.push(std::move(item));
}

void FileSink::write_frame(const schema::Frame& frame) {
    Impl& s = *m_impl;
    s.require(Impl::State::running, "write_frame");
    s.throw_if_failed();
    frame.validate(s.particles);
    if (!(frame.time >= s.last_frame_time)) {
        throw SchemaMismatch(fmt::format("{}: frame at t = {} s follows a frame at t = {} s; "
                                         "frames must be in time order",
                                         s.where(), frame.time, s.last_frame_time));
    }
    s.last_frame_time = frame.time;
    Item item;
    item.kind = Item::Kind::frame;
    {
        std::lock_guard lock(s.mutex);
        if (!s.free_frames.empty()) {
            item.frame = std::move(s.free_frames.back());
            s.free_frames.pop_back();
        }
    }
    item.frame.time = frame.time;
    item.frame.position.assign(frame.position.begin(), frame.position.end());
    item.frame.velocity.assign(frame.velocity.begin(), frame.velocity.end());
    item.bytes = (frame.position.size() + frame.velocity.size()) * sizeof(float);
    s.push(std::move(item));
}

void FileSink::write_ledger(const schema::LedgerRecord& row) {
    Impl& s = *m_impl;
    s.require(Impl::State::running, "write_ledger");
    s.throw_if_failed();
    Item item;
    item.kind = Item::Kind::ledger;
    item.row = row;
    item.bytes = sizeof(row);
    s.push(std::move(item));
}

void FileSink::flush() {
    Impl& s = *m_impl;
    s.require(Impl::State::running, "flush");
    s.throw_if_failed();
    Item item;
    item.kind = Item::Kind::flush;
    item.flush_ticket = ++s.flush_tickets;
    s.push(std::move(item));
    {
        std::unique_lock lock(s.mutex);
        s.cv_space.wait(lock, [&] { return s.flush_done >= s.flush_tickets || s.failed.load(); });
    }
    s.throw_if_failed();
}

void FileSink::end_run(const RunStatus& status) {
    Impl& s = *m_impl;
    s.require(Impl::State::running, "end_run");
    {
        std::lock_guard lock(s.mutex);
        s.end_status = status;
        s.stop = true;
    }
    s.cv_work.notify_one();
    s.thread.join();
    s.state = Impl::State::ended;
    s.throw_if_failed();
}

const std::filesystem::path& FileSink::path() const noexcept {
    return m_impl->path;
}

std::filesystem::path FileSink::xdmf_path() const {
    return m_impl->xdmf_path();
}

std::uint64_t FileSink::events_accepted() const noexcept {
    return m_impl->events_accepted;
}

double FileSink::producer_wait_seconds() const noexcept {
    return m_impl->wait_seconds;
}

} // namespace drumbeat::recorder
