#pragma once
/// @file event_sink.hpp
/// The interface every destination of a run implements (memory, HDF5 file, ZeroMQ stream…).
///
/// Contract, in call order:
///   begin_run(meta)        once, before anything else; meta.particles is complete
///   write_events(batch)    any number of times; batches in time order, never empty
///   write_frame(frame)     at each frame time, after all events up to that time
///   write_ledger(row)      right after the frame of the same time
///   flush()                may be called at any time; after it returns the data so far is durable
///                          as far as the sink can make it (a file: readable after a crash)
///   end_run(status)        once; the sink finishes and closes. No call follows.
/// A sink that cannot deliver throws IoError; it never drops data silently.
#include "drumbeat/schema/event_batch.hpp"
#include "drumbeat/schema/frame.hpp"
#include "drumbeat/schema/ledger_record.hpp"
#include "drumbeat/schema/run_meta.hpp"

#include <cstdint>
#include <string>

namespace drumbeat::recorder {

/// How a run ended, with the totals a receiver checks (the stream's `bye`).
struct RunStatus {
    bool complete = true;      ///< false: stopped early (signal, guard, error)
    std::string reason;        ///< why it stopped, when not complete
    double end_time = 0;       ///< s, simulation time reached
    std::uint64_t events = 0;  ///< total events written
    std::uint64_t frames = 0;  ///< total frames written
    std::uint64_t ledger_rows = 0;
};

class EventSink {
public:
    virtual ~EventSink() = default;
    virtual void begin_run(const schema::RunMeta& meta) = 0;
    virtual void write_events(const schema::EventBatch& batch) = 0;
    virtual void write_frame(const schema::Frame& frame) = 0;
    virtual void write_ledger(const schema::LedgerRecord& row) = 0;
    virtual void flush() = 0;
    virtual void end_run(const RunStatus& status) = 0;
};

} // namespace drumbeat::recorder
