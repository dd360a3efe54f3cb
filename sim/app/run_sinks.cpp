#include "run_sinks.hpp"

#include "drumbeat/recorder/file_sink.hpp"
#include "drumbeat/recorder/stream_sink.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_writer.hpp"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <unistd.h>

namespace drumbeat::sim::app {

namespace {

/// Fails at once (IoError naming the path) when `path` cannot be created or written, so that a
/// bad --out is reported before the drum is filled and settled. Touches nothing: a file that
/// appeared at --out and vanished again would read, to a watcher or after a kill, as a lost run.
void check_writable(const std::filesystem::path& path) {
    namespace fs = std::filesystem;
    const auto fail = [&](const std::string& why) {
        throw IoError(fmt::format("cannot write the run file {}: {}", path.string(), why));
    };
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
        fail("it is a directory");
    }
    if (fs::exists(path, ec)) {
        if (::access(path.c_str(), W_OK) != 0) {
            fail(std::strerror(errno));
        }
        schema::RunFileWriter::check_not_in_use(path);
        return;
    }
    const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
    if (::access(dir.c_str(), W_OK | X_OK) != 0) {
        fail(fmt::format("{} ({})", std::strerror(errno), dir.string()));
    }
}

} // namespace

recorder::FileSink* add_output_sinks(recorder::FanOutSink& sinks, const std::string& out,
                                     const std::vector<std::string>& streams, bool allow_remote,
                                     const std::atomic<bool>* stop,
                                     recorder::FileSinkOptions file_options) {
    std::vector<recorder::StreamEndpoint> specs;
    for (const auto& spec : streams) {
        specs.push_back(recorder::StreamEndpoint::parse(spec));
        if (specs.back().mode == recorder::StreamMode::pub_bind) {
            recorder::StreamEndpoint::check_bind(specs.back().address, allow_remote, "--stream");
        }
    }
    recorder::FileSink* file = nullptr;
    if (!out.empty()) {
        check_writable(out);
        auto owner = std::make_unique<recorder::FileSink>(out, std::move(file_options));
        file = owner.get();
        sinks.add(std::move(owner));
    }
    for (const auto& spec : specs) {
        // Lossless streams block while the receiver is busy (backpressure). A receiver that
        // stops (drumbeat-record on a full disk, a signal, a silence timeout) or dies closes its
        // connection and the next send fails at once; one that is alive but takes nothing for
        // a minute is stuck: stop with a clear error rather than hang.
        recorder::StreamSinkOptions options;
        options.send_timeout = kStreamSendTimeout;
        options.stop = stop;
        options.allow_remote = allow_remote;
        sinks.add(std::make_unique<recorder::StreamSink>(spec, options));
    }
    return file;
}

} // namespace drumbeat::sim::app
