#include "run_sinks.hpp"

#include "drumbeat/recorder/file_sink.hpp"
#include "drumbeat/recorder/stream_sink.hpp"

#include <memory>

namespace drumbeat::sim::app {

void add_output_sinks(recorder::FanOutSink& sinks, const std::string& out,
                      const std::vector<std::string>& streams) {
    if (!out.empty()) {
        sinks.add(std::make_unique<recorder::FileSink>(out));
    }
    for (const auto& spec : streams) {
        sinks.add(std::make_unique<recorder::StreamSink>(spec));
    }
}

} // namespace drumbeat::sim::app
