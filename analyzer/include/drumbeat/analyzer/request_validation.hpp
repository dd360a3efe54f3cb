#pragma once
/// @file request_validation.hpp
/// Parsing and checking of query-service requests (docs/SERVICE_PROTOCOL.md): every defect is a
/// ServiceError (bad_request, unknown_op, too_large) whose message names the field, the value
/// and what is allowed. Unknown fields are refused (a typo must not silently use a default).
#include "drumbeat/analyzer/acnn_index.hpp"
#include "drumbeat/analyzer/grid.hpp"
#include "drumbeat/analyzer/rrte.hpp"
#include "drumbeat/analyzer/time_window.hpp"

#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace drumbeat::analyzer {

/// The documented limits (defaults; `serve` options may lower or raise them).
struct ServiceLimits {
    std::size_t max_request_bytes = 64 * 1024; ///< bytes of one request
    int max_grid_n = 200;                      ///< n, axial and n_theta, each
    std::int64_t max_grid_cells = 8'000'000;   ///< cells of one grid
    std::int64_t max_total_cells = 16'000'000; ///< Σ over grids of cells × windows
    std::size_t max_grids = 8;                 ///< grids per request
    std::size_t max_windows = 64;              ///< windows per request
    std::size_t max_si_frames = 10'000;        ///< frames per si request
    double max_si_work = 2.0e9;                ///< frames × particles × (repeats + 2)
    int max_repeats = kMaxAcnnRepeats;         ///< si repeats (at most kMaxAcnnRepeats)
    std::size_t max_list_entries = 1000;       ///< runs per list reply
};

struct RrteQuery {
    std::string run;
    std::vector<GridSpec> grids;      ///< never empty (default one grid of 20)
    std::vector<TimeWindow> windows;  ///< empty: the run's span
    std::optional<std::string> pairs; ///< PairSelection list; nullopt: default_pairs
    RrteOptions rrte;
};

struct SiQuery {
    std::string run;
    std::vector<TimeWindow> windows; ///< empty: the run's span
    AcnnOptions acnn;
    bool profile = false; ///< the whole AcnnResult per frame, not only {time, si}
};

/// Parses the request bytes: at most max_request_bytes (too_large), JSON nested at most
/// schema::kMaxJsonDepth levels without duplicate keys (bad_request), an object with a string
/// "op" (bad_request).
[[nodiscard]] nlohmann::json parse_request(std::string_view bytes, const ServiceLimits& limits);

/// bad_request unless every key of `request` is in `allowed` ("op" and "id" always are).
void check_fields(const nlohmann::json& request, std::initializer_list<const char*> allowed);

/// The string field `key`; bad_request when missing (and required) or not a string.
[[nodiscard]] std::optional<std::string> string_field(const nlohmann::json& request,
                                                      const char* key, bool required);

[[nodiscard]] RrteQuery parse_rrte_query(const nlohmann::json& request,
                                         const ServiceLimits& limits);
[[nodiscard]] SiQuery parse_si_query(const nlohmann::json& request, const ServiceLimits& limits);

/// too_large when a grid of these has more than max_grid_cells cells or Σ cells × windows
/// exceeds max_total_cells.
void check_grid_cells(const std::vector<Grid>& grids, std::size_t windows,
                      const ServiceLimits& limits);

} // namespace drumbeat::analyzer
