#include "run_sinks.hpp"

#include "drumbeat/schema/error.hpp"

namespace drumbeat::sim::app {

void add_output_sinks(recorder::FanOutSink& /*sinks*/, const std::string& out,
                      const std::vector<std::string>& streams) {
    if (!out.empty()) {
        throw ConfigError("--out", "the file sink is not available in this build yet");
    }
    if (!streams.empty()) {
        throw ConfigError("--stream", "the stream sink is not available in this build yet");
    }
}

} // namespace drumbeat::sim::app
