#pragma once
/// @file run_sinks.hpp
/// Builds the sinks of a run from the command line: `--out RUN.h5` (file sink) and each
/// `--stream SPEC` (stream sink); with neither, events are counted and discarded.
#include "drumbeat/recorder/fan_out_sink.hpp"

#include <string>
#include <vector>

namespace drumbeat::sim::app {

void add_output_sinks(recorder::FanOutSink& sinks, const std::string& out,
                      const std::vector<std::string>& streams);

} // namespace drumbeat::sim::app
