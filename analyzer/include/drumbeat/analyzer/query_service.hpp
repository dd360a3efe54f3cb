#pragma once
/// @file query_service.hpp
/// The request handler of `drumbeat-analyze serve` (docs/SERVICE_PROTOCOL.md), independent of
/// sockets: one request (bytes of a JSON object) in, one reply (bytes of a JSON object) out.
///
///   {"op": "ping"} | {"op": "list"} | {"op": "info", "run": "a.h5"} | {"op": "stats"}
///   {"op": "rrte", "run": "a.h5", "grid": [20, "20x20x10"], "window": [[0, 5]],
///    "pairs": ["abrasive-media"], "normalize": "region", "time_norm": "duration"}
///   {"op": "si", "run": "a.h5", "window": [[0, 5]], "method": "r1", "grid": 20}
///   {"op": "shutdown"}   (only when allow_shutdown)
/// Replies {"ok": true, "result": {...}} or {"ok": false, "error": {"code", "message"}}; an
/// "id" given in the request is echoed. handle() never throws: every malformed request gets an
/// error reply and the service stays usable. Runs are addressed relative to the data directory
/// (DataDirectory) and cached in memory (RunCache), so a repeated rrte on another grid or
/// window is one pass over memory through the same RegionAccumulator as file replay.
/// handle() may be called from several threads (the cache locks; the rest is per call).
#include "drumbeat/analyzer/data_directory.hpp"
#include "drumbeat/analyzer/request_validation.hpp"
#include "drumbeat/analyzer/run_cache.hpp"
#include "drumbeat/schema/error.hpp"

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace drumbeat::analyzer {

struct QueryServiceOptions {
    /// The default budget of loaded runs: half the physical memory (sysconf), 2 GiB where the
    /// system does not say.
    [[nodiscard]] static std::size_t default_cache_bytes() noexcept;

    std::filesystem::path data_dir;
    ServiceLimits limits;
    std::size_t cache_bytes = default_cache_bytes(); ///< bytes of loaded runs
    bool allow_shutdown = false;                     ///< accept {"op": "shutdown"}
};

class QueryService {
public:
    /// Throws ConfigError("--data-dir") unless the data directory exists.
    explicit QueryService(QueryServiceOptions options);

    /// One request → one reply (JSON text). Never throws.
    [[nodiscard]] std::string handle(std::string_view request);
    /// The reply object (for tests); never throws.
    [[nodiscard]] nlohmann::json handle_json(std::string_view request);

    /// True once a shutdown request was accepted.
    [[nodiscard]] bool shutdown_requested() const noexcept { return m_shutdown.load(); }
    [[nodiscard]] const DataDirectory& data_directory() const noexcept { return m_data; }
    [[nodiscard]] const ServiceLimits& limits() const noexcept { return m_options.limits; }
    [[nodiscard]] RunCacheStats cache_stats() const { return m_cache.stats(); }

    /// An error reply for a request that never reached handle() (e.g. a multipart message).
    [[nodiscard]] static std::string error_reply(const char* code, const std::string& message);
    /// The message of a ConfigError from the analysis code shared with the CLI, in the words
    /// of a request: "--window: …" → "/window: …", "--min-particles" → "/min_particles".
    [[nodiscard]] static std::string request_wording(const drumbeat::ConfigError& e);

private:
    [[nodiscard]] nlohmann::json dispatch(const nlohmann::json& request);
    [[nodiscard]] nlohmann::json op_list(const nlohmann::json& request) const;
    [[nodiscard]] nlohmann::json op_info(const nlohmann::json& request);
    [[nodiscard]] nlohmann::json op_rrte(const nlohmann::json& request);
    [[nodiscard]] nlohmann::json op_si(const nlohmann::json& request);
    [[nodiscard]] nlohmann::json op_stats(const nlohmann::json& request) const;
    /// The cached run of `name` (bad_path, not_found, bad_run as ServiceError).
    [[nodiscard]] std::shared_ptr<const CachedRun> load(const std::string& name, bool& hit);

    QueryServiceOptions m_options;
    DataDirectory m_data;
    RunCache m_cache;
    std::atomic<bool> m_shutdown{false};
    std::atomic<std::uint64_t> m_requests{0};
    std::atomic<std::uint64_t> m_errors{0};
};

} // namespace drumbeat::analyzer
