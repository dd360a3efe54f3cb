// drumbeat-analyze serve --bind ENDPOINT --data-dir DIR: the JSON query service over ZeroMQ
// (docs/SERVICE_PROTOCOL.md).
#include "commands.hpp"
#include "drumbeat/analyzer/query_server.hpp"
#include "drumbeat/analyzer/query_service.hpp"

#include <atomic>
#include <cctype>
#include <charconv>
#include <cmath>
#include <csignal>
#include <fmt/format.h>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace drumbeat::analyzer::app {

namespace {

QueryServer* g_server = nullptr;

extern "C" void on_serve_signal(int /*signal*/) {
    if (g_server != nullptr) {
        g_server->stop(); // an atomic store: async-signal-safe
    }
}

struct ServeArgs {
    std::string bind = "tcp://127.0.0.1:5557";
    std::string data_dir;
    bool allow_remote = false;
    bool allow_shutdown = false;
    double cache_mib = 0.0;   ///< 0: QueryServiceOptions::default_cache_bytes()
    std::string cache_memory; ///< "8GiB" etc.; overrides cache_mib when given
    ServiceLimits limits;
};

/// Bytes of a size such as "8GiB", "512MiB", "2G" (binary units: K, M, G, T with or without
/// "iB"; "B" or none: bytes); nullopt when it is not one.
std::optional<double> parse_bytes(const std::string& text) {
    std::size_t used = 0;
    double value = 0.0;
    try {
        value = std::stod(text, &used);
    } catch (const std::exception&) {
        return std::nullopt;
    }
    std::string unit = text.substr(used);
    for (auto& c : unit) {
        c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    }
    static const std::vector<std::pair<std::string, double>> units = {
        {"", 1.0},       {"B", 1.0},    {"K", 0x1p10},   {"KIB", 0x1p10}, {"M", 0x1p20},
        {"MIB", 0x1p20}, {"G", 0x1p30}, {"GIB", 0x1p30}, {"T", 0x1p40},   {"TIB", 0x1p40}};
    for (const auto& [name, scale] : units) {
        if (unit == name && value > 0.0 && std::isfinite(value)) {
            return value * scale;
        }
    }
    return std::nullopt;
}

void run_serve(const ServeArgs& a) {
    QueryServiceOptions o;
    o.data_dir = a.data_dir;
    o.limits = a.limits;
    o.allow_shutdown = a.allow_shutdown;
    const double cache_bytes =
        !a.cache_memory.empty()
            ? *parse_bytes(a.cache_memory)
            : (a.cache_mib > 0.0 ? a.cache_mib * 1024.0 * 1024.0
                                 : static_cast<double>(QueryServiceOptions::default_cache_bytes()));
    o.cache_bytes = static_cast<std::size_t>(cache_bytes);
    QueryService service(o);
    QueryServer server(service, {a.bind, a.allow_remote, std::chrono::milliseconds(100)});
    std::cerr << fmt::format("drumbeat-analyze serve: {} on {} (cache {:.0f} MiB{})\n",
                             service.data_directory().root().string(), server.endpoint(),
                             cache_bytes / (1024.0 * 1024.0),
                             a.allow_shutdown ? ", shutdown allowed" : "");
    g_server = &server;
    const auto previous_int = std::signal(SIGINT, on_serve_signal);
    const auto previous_term = std::signal(SIGTERM, on_serve_signal);
    const std::uint64_t answered = server.serve();
    std::signal(SIGINT, previous_int);
    std::signal(SIGTERM, previous_term);
    g_server = nullptr;
    std::cerr << fmt::format("drumbeat-analyze serve: stopped after {} requests\n", answered);
}

} // namespace

void add_serve_command(CLI::App& app) {
    auto a = std::make_shared<ServeArgs>();
    auto* sub = app.add_subcommand("serve", "JSON request/reply query service over ZeroMQ on "
                                            "the runs of a data directory");
    sub->add_option("--bind", a->bind,
                    "ZeroMQ endpoint to bind (default tcp://127.0.0.1:5557; loopback only "
                    "unless --allow-remote)");
    sub->add_option("--data-dir", a->data_dir, "directory whose run files can be queried")
        ->required();
    sub->add_flag("--allow-remote", a->allow_remote, "allow a bind reachable from other hosts");
    sub->add_flag("--allow-shutdown", a->allow_shutdown, "accept {\"op\": \"shutdown\"}");
    sub->add_option("--cache-mib", a->cache_mib,
                    fmt::format("memory for loaded runs, MiB (default half the physical "
                                "memory, here {:.0f})",
                                static_cast<double>(QueryServiceOptions::default_cache_bytes()) /
                                    (1024.0 * 1024.0)))
        ->check(CLI::Validator(
            [](const std::string& text) {
                // CLI::PositiveNumber printed its range's upper end, 1.8e308, in 300 digits.
                double v = 0.0;
                const char* end = text.data() + text.size();
                const auto [ptr, ec] = std::from_chars(text.data(), end, v);
                return ec == std::errc() && ptr == end && std::isfinite(v) && v > 0.0
                           ? std::string()
                           : fmt::format("'{}'; allowed: a positive number of MiB", text);
            },
            "MIB"));
    sub->add_option("--cache-memory", a->cache_memory,
                    "memory for loaded runs with a unit, e.g. 8GiB, 512MiB (binary units K, M, G, "
                    "T; overrides --cache-mib); a run that does not fit is refused (too_large)")
        ->check(CLI::Validator(
            [](const std::string& v) {
                return parse_bytes(v) ? std::string()
                                      : "'" + v +
                                            "'; allowed: a positive size such as 8GiB, 512MiB, "
                                            "2G or 1000000 (bytes)";
            },
            "SIZE"));
    // Each limit is a positive count (a negative or zero one would refuse every request or,
    // read as unsigned, none).
    sub->add_option("--max-request-bytes", a->limits.max_request_bytes,
                    "largest request, 64 to 1073741824 bytes (default 65536)")
        ->check(CLI::Range(std::size_t{64}, std::size_t{1} << 30));
    sub->add_option("--max-grid-n", a->limits.max_grid_n,
                    "largest n/axial, 1 to 100000 (default 200)")
        ->check(CLI::Range(1, 100'000));
    sub->add_option("--max-grid-cells", a->limits.max_grid_cells,
                    "most cells of one grid, 1 to 2147483645 (default 8000000)")
        ->check(CLI::Range(std::int64_t{1}, std::int64_t{2'147'483'645}));
    sub->add_option("--max-windows", a->limits.max_windows,
                    "most windows, 1 to 100000 (default 64)")
        ->check(CLI::Range(std::size_t{1}, std::size_t{100'000}));
    sub->callback([a] { run_serve(*a); });
}

} // namespace drumbeat::analyzer::app
