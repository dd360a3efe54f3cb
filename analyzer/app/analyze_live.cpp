// drumbeat-analyze live (--connect ENDPOINT | --listen ENDPOINT) [options]: running RRTE and SI
// of a streaming run, and at `bye` the final rrte JSON (the format of `drumbeat-analyze rrte`).
#include "analyze_options.hpp"
#include "commands.hpp"
#include "drumbeat/analyzer/live_source.hpp"
#include "drumbeat/recorder/stream_endpoint.hpp"
#include "drumbeat/recorder/stream_receiver.hpp"
#include "drumbeat/schema/error.hpp"

#include <atomic>
#include <cmath>
#include <csignal>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <iostream>
#include <memory>

namespace drumbeat::analyzer::app {

namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void on_live_signal(int /*signal*/) {
    g_interrupted = true;
}

struct LiveArgs {
    std::string connect;
    std::string listen;
    double every = 1.0;
    double idle_timeout = 0.0;
    bool allow_remote = false;
    AnalysisOptions options;
};

LiveSourceOptions live_options(const LiveArgs& a) {
    LiveSourceOptions o;
    o.grids.clear();
    for (const auto& g : a.options.grids) {
        o.grids.push_back(parse_grid(g, a.options.cylindrical));
    }
    if (o.grids.empty()) {
        GridSpec spec;
        spec.kind = a.options.cylindrical ? GridKind::cylindrical : GridKind::cartesian;
        spec.n = kDefaultGrid;
        o.grids.push_back(spec);
    }
    for (const auto& w : a.options.windows) {
        o.windows.push_back(parse_window(w));
    }
    o.pairs = a.options.pairs;
    o.rrte.normalize = parse_normalize(a.options.normalize);
    o.rrte.time_norm = parse_time_norm(a.options.time_norm);
    o.rrte.min_particles = a.options.min_particles;
    o.every = a.every;
    return o;
}

std::string optional_text(const std::optional<double>& v, const char* format) {
    return v ? fmt::format(fmt::runtime(format), *v) : std::string("n/a");
}

void run_live(const LiveArgs& a) {
    if (a.connect.empty() == a.listen.empty()) {
        throw ConfigError("--connect", "give exactly one of --connect ENDPOINT (SUB to a pub: "
                                       "stream) or --listen ENDPOINT (PULL, lossless)");
    }
    (void)parse_format(a.options.format, {OutputFormat::json});
    if (!std::isfinite(a.idle_timeout) || a.idle_timeout < 0.0) {
        // NaN compared false with every idle time, and a negative one was never exceeded: both
        // waited forever, like 0.
        throw ConfigError("--idle-timeout",
                          fmt::format("{} s; allowed: a finite number of seconds >= 0 (0: wait "
                                      "until the bye or Ctrl-C)",
                                      a.idle_timeout));
    }
    LiveSource live(live_options(a));
    live.on_progress([](const LiveProgress& p) {
        std::cerr << fmt::format("drumbeat-analyze live: t = {:.3f} s  total RRTE = {} W/particle"
                                 "  SI = {}  events = {}  energy = {:.6g} J  lost = {}\n",
                                 p.time, optional_text(p.total_rrte, "{:.6g}"),
                                 optional_text(p.si, "{:.3f}"), p.events, p.energy, p.lost);
    });
    recorder::StreamReceiverOptions ro;
    ro.endpoint = a.connect.empty() ? a.listen : a.connect;
    ro.mode =
        a.connect.empty() ? recorder::ReceiveMode::pull_bind : recorder::ReceiveMode::sub_connect;
    ro.log_name = "drumbeat-analyze live";
    ro.allow_remote = a.allow_remote;
    // The option named in the message (the receiver would say "stream receiver endpoint").
    recorder::StreamEndpoint::check_address(ro.endpoint, !a.listen.empty(),
                                            a.listen.empty() ? "--connect" : "--listen");
    if (!a.listen.empty()) {
        recorder::StreamEndpoint::check_bind(a.listen, a.allow_remote, "--listen");
    }
    recorder::StreamReceiver rx(ro);
    std::cerr << fmt::format("drumbeat-analyze live: {} {}\n",
                             a.connect.empty() ? "listening on" : "connected to", rx.endpoint());
    g_interrupted = false;
    const auto previous_int = std::signal(SIGINT, on_live_signal);
    const auto previous_term = std::signal(SIGTERM, on_live_signal);
    auto last_message = std::chrono::steady_clock::now();
    while (!g_interrupted && !live.finished()) {
        auto m = rx.receive(std::chrono::milliseconds(200));
        if (!m) {
            const double idle =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - last_message)
                    .count();
            if (a.idle_timeout > 0.0 && idle > a.idle_timeout) {
                std::cerr << fmt::format("drumbeat-analyze live: nothing received for {} s; "
                                         "stopping\n",
                                         a.idle_timeout);
                break;
            }
            continue;
        }
        last_message = std::chrono::steady_clock::now();
        try {
            live.feed(*m);
        } catch (const SchemaMismatch& e) {
            std::cerr << "drumbeat-analyze live: warning: message skipped: " << e.what() << "\n";
        }
    }
    rx.close();
    std::signal(SIGINT, previous_int);
    std::signal(SIGTERM, previous_term);
    if (!live.started()) {
        throw IoError(fmt::format("live: no hello received on {}; nothing to report", ro.endpoint));
    }
    if (!live.finished()) {
        live.finish_incomplete();
        std::cerr << "drumbeat-analyze live: warning: the stream ended without bye; the result "
                     "covers what arrived\n";
    }
    const auto stream = live.stream_json();
    if (stream.value("lost", 0) > 0) {
        std::cerr << fmt::format("drumbeat-analyze live: warning: {} messages lost (sequence "
                                 "gaps); the maps are incomplete\n",
                                 stream["lost"].get<std::uint64_t>());
    }
    std::cerr << "drumbeat-analyze live: stream " << stream.dump() << "\n";
    emit(live.result_json(), a.options.out);
    if (!live.complete()) {
        // The result is written (it says "complete": false); the exit status says it too, as
        // drumbeat-record's does for a run it could not record whole.
        std::vector<std::string> why;
        if (!live.finished()) {
            why.emplace_back("no bye");
        } else if (live.stats().lost == 0 && live.stats().refused == 0) {
            why.emplace_back("the sender's bye says incomplete, or the stream was joined after "
                             "its start");
        }
        if (live.stats().lost > 0) {
            why.push_back(fmt::format("{} messages lost", live.stats().lost));
        }
        if (live.stats().refused > 0) {
            why.push_back(fmt::format("{} messages refused (bad contents)", live.stats().refused));
        }
        throw Error(fmt::format("live: the stream from {} is incomplete ({}); the result "
                                "covers what arrived and says \"complete\": false",
                                ro.endpoint, fmt::join(why, ", ")));
    }
}

} // namespace

void add_live_command(CLI::App& app) {
    auto a = std::make_shared<LiveArgs>();
    auto* sub = app.add_subcommand(
        "live", "Running RRTE and SI of a streaming run; at bye the final rrte JSON");
    auto* c = sub->add_option("--connect", a->connect,
                              "SUB-connect to a best-effort pub: stream (sim --stream pub:..., "
                              "drumbeat-record --forward); gaps are reported");
    auto* l = sub->add_option("--listen", a->listen,
                              "PULL-bind ENDPOINT (lossless; the sim's --stream connects)");
    c->excludes(l);
    sub->add_flag("--allow-remote", a->allow_remote,
                  "let --listen bind an address reachable from other machines (default: "
                  "loopback and ipc only)");
    sub->add_option("--every", a->every,
                    "seconds of simulated time between progress lines on stderr (default 1; "
                    "0: none)");
    sub->add_option("--idle-timeout", a->idle_timeout,
                    "stop after this many wall-clock seconds without a message (default 0: "
                    "wait until bye or Ctrl-C)");
    add_common_options(*sub, a->options,
                       opt::grid | opt::window | opt::pairs | opt::normalize | opt::time_norm |
                           opt::output,
                       "json");
    sub->callback([a] { run_live(*a); });
}

} // namespace drumbeat::analyzer::app
