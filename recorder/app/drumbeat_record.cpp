// drumbeat-record --listen ENDPOINT --out RUN.h5 [--timeout S] [--wait S] [--forward pub:ENDPOINT]
//                 [--allow-remote]
//
// Binds a PULL socket at ENDPOINT, records one streamed run through the file sink (the file is
// the one `drumbeat-sim --out` writes), checks the bye totals and prints a summary
// (docs/RECORDER_STREAMS.md "Streams"). Binds loopback and ipc only, unless --allow-remote.
// Exit codes: 0 the run is complete and every total matches; 2 bad options or an output that
// cannot be written (also when writing fails during the run: a full disk); 1 anything else
// (incomplete run, mismatch, sender died, signal, no run received).
#include "drumbeat/recorder/fan_out_sink.hpp"
#include "drumbeat/recorder/file_sink.hpp"
#include "drumbeat/recorder/stream_endpoint.hpp"
#include "drumbeat/recorder/stream_receiver.hpp"
#include "drumbeat/recorder/stream_recorder.hpp"
#include "drumbeat/recorder/stream_sink.hpp"
#include "drumbeat/schema/compression.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_writer.hpp"

#include <CLI/CLI.hpp>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <unistd.h>

namespace {

using namespace drumbeat;

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void on_signal(int /*signal*/) {
    g_stop.store(true);
}

void install_signal_handlers() {
    struct sigaction action {};
    action.sa_handler = &on_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0; // no SA_RESTART: a blocking poll returns EINTR at once
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
}

std::chrono::milliseconds seconds_option(double s, const char* name, bool allow_negative) {
    if (!std::isfinite(s) || (s <= 0 && !(allow_negative && s < 0))) {
        throw ConfigError(name, fmt::format("{} s; allowed: > 0{}", s,
                                            allow_negative ? " (or negative: forever)" : ""));
    }
    return std::chrono::milliseconds(static_cast<std::int64_t>(std::llround(s * 1000.0)));
}

/// The output must be creatable: an existing directory we may write, and no directory at `out`.
void check_output(const std::filesystem::path& out) {
    namespace fs = std::filesystem;
    if (out.empty()) {
        throw ConfigError("--out", "empty; allowed: the path of the run file to write");
    }
    const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
        throw IoError(
            fmt::format("{}: the directory {} does not exist", out.string(), dir.string()));
    }
    if (fs::is_directory(out, ec)) {
        throw IoError(fmt::format("{}: is a directory; allowed: a file path", out.string()));
    }
    if (::access(dir.c_str(), W_OK | X_OK) != 0 ||
        (fs::exists(out, ec) && ::access(out.c_str(), W_OK) != 0)) {
        throw IoError(fmt::format("{}: not writable", out.string()));
    }
    // Another process writing (or reading) the file there: refused now, not at the hello, when
    // the sender would be stopped and its run lost.
    schema::RunFileWriter::check_not_in_use(out);
}

int run(int argc, char** argv) {
    CLI::App app{"drumbeat-record: records a streamed run (drumbeat-sim --stream) into a run file"};
    std::string listen;
    std::string out;
    double timeout_s = 10.0;
    double wait_s = -1.0;
    std::string forward;
    std::string compression;
    int hwm = 64;
    bool allow_remote = false;
    app.add_option("--listen", listen,
                   "endpoint to bind a PULL socket at: tcp://HOST:PORT, tcp://127.0.0.1:* (the "
                   "port is printed), ipc:///PATH")
        ->required();
    app.add_option("--out", out, "run file to write (HDF5)")->required();
    app.add_option("--timeout", timeout_s,
                   "seconds of silence after the hello before the run is closed as incomplete")
        ->capture_default_str();
    app.add_option("--wait", wait_s, "seconds to wait for the hello (negative: forever)")
        ->capture_default_str();
    app.add_option("--forward", forward,
                   "also forward the run to live viewers: pub:ENDPOINT (best effort, binds)");
    app.add_option("--compression", compression,
                   "run-file compression: none, deflate, lz4, shuffle-lz4, blosc-lz4, "
                   "blosc-bitshuffle-lz4, blosc-zstd (default: the sender's scene "
                   "output.compression, else lz4)");
    app.add_option("--hwm", hwm, "receive high-water mark in messages")->capture_default_str();
    app.add_flag("--allow-remote", allow_remote,
                 "allow --listen and --forward to bind an address reachable from other machines "
                 "(default: loopback and ipc only)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : 2;
    }

    std::unique_ptr<recorder::StreamReceiver> receiver;
    recorder::FanOutSink sinks;
    recorder::StreamSink* forward_sink = nullptr; // owned by `sinks`
    recorder::StreamRecorderOptions options;
    try {
        options.silence_timeout = seconds_option(timeout_s, "--timeout", false);
        options.hello_timeout = seconds_option(wait_s, "--wait", true);
        recorder::StreamEndpoint::check_address(listen, true, "--listen");
        recorder::StreamEndpoint::check_bind(listen, allow_remote, "--listen");
        check_output(out);
        recorder::StreamReceiverOptions ro;
        ro.endpoint = listen;
        ro.mode = recorder::ReceiveMode::pull_bind;
        ro.allow_remote = allow_remote;
        ro.high_water_mark = hwm;
        ro.log_name = "drumbeat-record";
        receiver = std::make_unique<recorder::StreamReceiver>(ro);
        recorder::FileSinkOptions file_options;
        if (!compression.empty()) {
            file_options.writer.compression =
                schema::checked_compression(compression, "--compression");
        }
        sinks.add(std::make_unique<recorder::FileSink>(out, file_options));
        if (!forward.empty()) {
            const auto spec = recorder::StreamEndpoint::parse(forward);
            if (spec.mode != recorder::StreamMode::pub_bind) {
                throw ConfigError("--forward", fmt::format("'{}'; allowed: pub:ENDPOINT (a PUB "
                                                           "that binds, for live viewers)",
                                                           forward));
            }
            recorder::StreamEndpoint::check_bind(spec.address, allow_remote, "--forward");
            recorder::StreamSinkOptions fo;
            fo.allow_remote = allow_remote;
            auto pub = std::make_unique<recorder::StreamSink>(spec, fo);
            fmt::print(stderr, "drumbeat-record: forwarding on pub:{}\n", pub->endpoint());
            forward_sink = pub.get();
            sinks.add(std::move(pub));
        }
    } catch (const ConfigError& e) {
        fmt::print(stderr, "drumbeat-record: error: {}\n", e.what());
        return 2;
    } catch (const Error& e) {
        fmt::print(stderr, "drumbeat-record: error: {}\n", e.what());
        return 2;
    }

    install_signal_handlers();
    fmt::print(stderr, "drumbeat-record: listening on {}\n", receiver->endpoint());
    std::fflush(stderr);

    recorder::StreamRecorder recorder(*receiver, sinks, options);
    const recorder::RecordResult result = recorder.run(g_stop);
    if (result.end == recorder::RecordEnd::sink_error) {
        // The output failed (not creatable, or a full disk during the run). The receiver is
        // closed, so the sender has stopped; the file sink has closed what HDF5 let it close.
        // HDF5 1.10.8 keeps a file whose close failed in its id table and its atexit handler
        // then crashes closing it again (docs/RECORDER.md): leave without atexit handlers.
        fmt::print(stderr, "drumbeat-record: error: {}\n", result.message);
        if (result.events > 0 || result.frames > 0) {
            fmt::print(stderr, "drumbeat-record: {}\n", recorder::summary_line(result));
            fmt::print(stderr,
                       "drumbeat-record: wrote INCOMPLETE {} (what was flushed before the "
                       "failure)\n",
                       out);
        }
        // No destructor runs: close the sockets here (their ipc socket files go with them).
        receiver->close();
        if (forward_sink != nullptr) {
            forward_sink->close();
        }
        std::fflush(nullptr);
        std::_Exit(2);
    }
    const bool wrote = result.end != recorder::RecordEnd::no_hello;
    fmt::print(stderr, "drumbeat-record: {}\n", recorder::summary_line(result));
    if (wrote) {
        fmt::print(stderr, "drumbeat-record: {} {} (last time {:.6g} s)\n",
                   result.complete() ? "wrote" : "wrote INCOMPLETE", out, result.last_time);
    }
    return result.complete() ? 0 : 1;
}

} // namespace

int main(int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "drumbeat-record: error: %s\n", e.what());
        return 1;
    }
}
