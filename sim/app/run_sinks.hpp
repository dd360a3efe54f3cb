#pragma once
/// @file run_sinks.hpp
/// Builds the sinks of a run from the command line: `--out RUN.h5` (file sink) and each
/// `--stream SPEC` (stream sink); with neither, events are counted and discarded.
#include "drumbeat/recorder/fan_out_sink.hpp"
#include "drumbeat/recorder/file_sink.hpp"

#include <atomic>
#include <chrono>
#include <string>
#include <vector>

namespace drumbeat::sim::app {

/// How long a lossless --stream waits for a receiver that takes nothing (StreamSinkOptions::
/// send_timeout; docs/RECORDER_STREAMS.md "Recording a run").
inline constexpr std::chrono::seconds kStreamSendTimeout{60};

/// `allow_remote`: --allow-remote (a `pub:` stream may bind beyond loopback). `stop`: the run's
/// SIGINT/SIGTERM flag: a stream blocked on its receiver gives up when it is set, so a signal
/// stops the run cleanly. Returns the file sink (null without `out`), made with `file_options`.
recorder::FileSink* add_output_sinks(recorder::FanOutSink& sinks, const std::string& out,
                                     const std::vector<std::string>& streams,
                                     bool allow_remote = false,
                                     const std::atomic<bool>* stop = nullptr,
                                     recorder::FileSinkOptions file_options = {});

} // namespace drumbeat::sim::app
