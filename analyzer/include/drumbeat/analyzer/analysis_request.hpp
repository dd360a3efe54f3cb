#pragma once
/// @file analysis_request.hpp
/// The common analysis options of drumbeat-analyze (docs/DESIGN.md §7), parsed and validated
/// against a run: `--grid N` or `--grid NxNxN'` (repeatable; cylindrical with `--cylindrical`, then
/// `NxMxN'` = rings × sectors × layers), `--window T0:T1` (repeatable, half-open [t0, t1)),
/// `--pairs a-b,c-d|all`, `--normalize region|run|none`, `--time-norm duration|frames`,
/// `--min-particles X`, `--format json|csv|h5`, `--out FILE`.
/// Every failure is a ConfigError whose pointer is the option ("--grid: bad grid '20x'; …").
#include "drumbeat/analyzer/grid.hpp"
#include "drumbeat/analyzer/rrte.hpp"
#include "drumbeat/analyzer/time_window.hpp"
#include "drumbeat/schema/run_meta.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace drumbeat::analyzer {

enum class OutputFormat : std::uint8_t { json, csv, h5, text };

[[nodiscard]] std::string to_string(OutputFormat f);
/// Parses `text` as one of `allowed` (e.g. {json, csv, h5}); ConfigError("--format") otherwise.
[[nodiscard]] OutputFormat parse_format(std::string_view text,
                                        const std::vector<OutputFormat>& allowed);

/// The options exactly as given (strings), before validation against a run.
struct AnalysisOptions {
    std::vector<std::string> grids; ///< empty: one grid of kDefaultGrid
    bool cylindrical = false;
    std::vector<std::string> windows; ///< empty: the whole run
    std::string pairs; ///< empty: the run's media–abrasive pair(s), by species role
    std::string normalize = "region";
    std::string time_norm = "duration";
    double min_particles = 1.0;
    std::string format = "json";
    std::string out; ///< empty: stdout
};

/// Validated options for one run.
struct AnalysisRequest {
    std::vector<GridSpec> grids;
    std::vector<TimeWindow> windows;
    std::string pair_list;               ///< for PairSelection
    std::vector<std::string> pair_names; ///< canonical names, table order
    RrteOptions rrte;
    OutputFormat format = OutputFormat::json;
    std::string out;
};

inline constexpr int kDefaultGrid = 20;
inline constexpr int kMaxGridCells = 1 << 24; ///< cells per grid accepted from the command line

/// "20" → n = 20, N' from the drum; "20x20x10" → n = 20, axial = 10 (Cartesian: the two
/// cross-section counts must agree); cylindrical "10x36x20" → 10 rings, 36 sectors, 20 layers.
[[nodiscard]] GridSpec parse_grid(std::string_view text, bool cylindrical);
/// "T0:T1" (decimal seconds) with t1 > t0, both finite.
[[nodiscard]] TimeWindow parse_window(std::string_view text);
/// Throws ConfigError("--window") unless span.t0 <= w.t0 and w.t1 <= span.t1 (relative
/// tolerance 1e-9); `run` names the run in the message.
void check_window_in_run(const TimeWindow& w, const TimeWindow& span, std::string_view run);
/// The test of check_window_in_run: `w` lies inside `span` (within its tolerance).
[[nodiscard]] bool window_in_run(const TimeWindow& w, const TimeWindow& span);
/// Comma list of the pairs joining a media species with an abrasive species (table order).
/// ConfigError("--pairs") listing the run's pairs if there is none.
[[nodiscard]] std::string default_pairs(const schema::RunMeta& meta);

/// Validates `options` against the run (meta, span, name) and fills the defaults: grid 20,
/// window = span, pairs = default_pairs. `formats` lists the formats this subcommand writes.
[[nodiscard]] AnalysisRequest resolve(const AnalysisOptions& options, const schema::RunMeta& meta,
                                      const TimeWindow& span, std::string_view run,
                                      const std::vector<OutputFormat>& formats);

} // namespace drumbeat::analyzer
