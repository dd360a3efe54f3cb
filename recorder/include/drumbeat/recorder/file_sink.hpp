#pragma once
/// @file file_sink.hpp
/// The HDF5 file sink: a run written through schema::RunFileWriter on ONE writer thread fed by
/// a bounded queue (docs/RECORDER.md "File sink", docs/HDF5_LAYOUT.md).
///
///   recorder::FileSink sink("run.h5");          // nothing touches the disk yet
///   sink.begin_run(meta);                        // creates run.h5 now: IoError if it cannot
///   sink.write_events(batch);                    // copies into the queue, returns
///   ...
///   sink.end_run(status);                        // drains, closes, writes run.xmf
///
/// Threading: begin_run creates the file on the caller's thread and starts the writer thread;
/// write_events / write_frame / write_ledger copy their argument into the queue and return at
/// once unless the queue already holds `queue_bytes` (backpressure: the caller waits for the
/// writer, nothing is dropped). The writer flushes the file (RunFileWriter::flush, H5Fflush) at
/// least every `flush_interval` of wall time while data arrives, and when idle with unflushed
/// data. All sink calls must come from one producer thread (the EventSink contract).
///
/// Errors: order, ids and frame-size errors are checked on the caller's thread and thrown at
/// once (SchemaMismatch), so the writer thread only meets I/O errors. A writer-thread error
/// (disk full, …) is stored and rethrown as IoError by every later call, including end_run; the
/// file then keeps /meta complete = 0. Never is a file reported complete that is not.
///
/// Completion: end_run(status) writes everything queued, then closes with complete = 1 only if
/// status.complete; otherwise (signal, guard, error) it flushes everything and closes with
/// complete = 0 ("stopped early"). The destructor without end_run does the latter, silently.
#include "drumbeat/recorder/event_sink.hpp"
#include "drumbeat/schema/checkpoint.hpp"
#include "drumbeat/schema/run_file_writer.hpp"

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace drumbeat::recorder {

/// What the writer thread has made durable, reported after every flush.
struct FileSinkFlushInfo {
    std::uint64_t events = 0;       ///< rows in /events after this flush
    std::uint64_t frames = 0;       ///< rows in /frames
    std::uint64_t ledger_rows = 0;  ///< rows in /ledger
    double last_event_time = 0;     ///< s, time of the last event flushed (0 if none)
    std::uint64_t flush_number = 0; ///< 1, 2, … in order
};

struct FileSinkOptions {
    /// Longest wall time between a row reaching the writer thread and its flush (must be > 0).
    std::chrono::milliseconds flush_interval{1000};
    /// Byte budget of the queue (event records, ids, frame arrays, ledger rows not yet written).
    /// A producer waits while the queue holds this much; an item larger than the budget is
    /// admitted alone. 16 MiB ≈ 100 batches of 4,096 events (without ids): a small budget keeps
    /// the recycled batch buffers in cache (docs/RECORDER.md: 6 ns/event to copy at 4 MiB,
    /// 30–60 ns at 64 MiB), a large one rides out longer disk stalls.
    std::size_t queue_bytes = std::size_t{16} << 20;
    /// Chunking and index of the file (schema::RunFileWriterOptions).
    schema::RunFileWriterOptions writer{};
    /// Write the ParaView sidecar RUN.xmf (schema::XdmfWriter) at end_run.
    bool write_xdmf = true;
    /// Also rewrite RUN.xmf after a flush when frames were added and this much wall time passed
    /// since it was last written (0: only at end_run). It names only flushed frames.
    std::chrono::milliseconds xdmf_refresh_interval{10000};
    /// Called on the writer thread after each flush (progress lines, tests). Must not throw and
    /// must not call back into the sink.
    std::function<void(const FileSinkFlushInfo&)> on_flush;
    /// String and number attributes added to /meta when the file is created (a branched run's
    /// parent, docs/HDF5_LAYOUT.md).
    std::vector<std::pair<std::string, std::string>> meta_strings;
    std::vector<std::pair<std::string, double>> meta_numbers;
};

class FileSink final : public EventSink {
public:
    /// Stores the path and options; throws ConfigError for flush_interval <= 0 or
    /// queue_bytes == 0. The file is created by begin_run.
    explicit FileSink(std::filesystem::path path, FileSinkOptions options = {});
    FileSink(const FileSink&) = delete;
    FileSink& operator=(const FileSink&) = delete;
    /// Without end_run: drains the queue and closes the file with complete = 0; never throws.
    ~FileSink() override;

    /// Creates the file (truncating it) with /meta and /particles and starts the writer thread.
    /// IoError naming the path if it cannot be created; InternalError if called twice.
    void begin_run(const schema::RunMeta& meta) override;
    /// Instead of begin_run: continues the existing file from one of its checkpoints
    /// (schema::RunFileWriter::resume: everything written after it is dropped) and starts the
    /// writer thread. `particles`: the run's particle count; `scene_json`, when not empty,
    /// replaces /meta/scene (a resume to a longer duration).
    void resume_run(const schema::Checkpoint& checkpoint, std::size_t particles,
                    const std::string& scene_json = {});
    /// Queues a checkpoint (schema::RunFileWriter::write_checkpoint) and waits until the writer
    /// thread has written it, after everything queued before it, with the counts of that
    /// moment: once this returns, a kill leaves a file that resumes from here or later.
    void write_checkpoint(schema::Checkpoint checkpoint);
    /// Starts `checkpoint` as the file's next checkpoint, written as it is made
    /// (schema::RunFileWriter::begin_checkpoint, on the writer thread, after everything queued
    /// before it): checkpoint.writer queues each array that checkpoint.drain() hands over, and
    /// the writer thread writes it into the checkpoint's slot and releases it. Then
    /// write_checkpoint(checkpoint) writes the arrays it still holds and commits it.
    void begin_checkpoint(schema::Checkpoint& checkpoint);
    /// Validates (SchemaMismatch: EventBatch::validate, time before the previous batch, ids
    /// present in some batches and not others), then queues a copy. Empty batches are ignored.
    void write_events(const schema::EventBatch& batch) override;
    /// SchemaMismatch unless 3·N positions and velocities (N = meta.particles.size()) and time
    /// not before the previous frame.
    void write_frame(const schema::Frame& frame) override;
    void write_ledger(const schema::LedgerRecord& row) override;
    /// Blocks until everything queued so far is written and flushed (H5Fflush).
    void flush() override;
    /// Drains, closes (complete = status.complete; end_time = status.end_time when > 0, else the
    /// latest time written), writes RUN.xmf, joins the writer. Throws IoError if the writer
    /// failed at any point (the file is then closed as complete = 0, as far as it can be).
    void end_run(const RunStatus& status) override;

    [[nodiscard]] const std::filesystem::path& path() const noexcept;
    /// RUN.xmf next to RUN.h5 (the path with its extension replaced by .xmf).
    [[nodiscard]] std::filesystem::path xdmf_path() const;
    /// Events accepted by write_events so far (queued or written).
    [[nodiscard]] std::uint64_t events_accepted() const noexcept;
    /// Wall time the producer spent waiting for queue space (backpressure), in seconds.
    [[nodiscard]] double producer_wait_seconds() const noexcept;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

} // namespace drumbeat::recorder
