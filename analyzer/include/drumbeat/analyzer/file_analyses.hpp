#pragma once
/// @file file_analyses.hpp
/// Analyses of one run file shared by `drumbeat-analyze` and the Python module `drumbeat`
/// (docs/PYTHON.md): both call these, so the two give the same numbers for the same arguments.
#include "drumbeat/analyzer/analysis_request.hpp"
#include "drumbeat/analyzer/file_source.hpp"
#include "drumbeat/analyzer/rrte.hpp"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace drumbeat::analyzer {

/// What `drumbeat-analyze info` prints: meta, species with particle counts, pairs with event
/// counts, time span, frames, completeness (docs/ANALYZER_CLI.md).
[[nodiscard]] nlohmann::json run_info_json(const FileSource& src);

/// Every (grid, window) RRTE result of the request, grid-major, from one pass over the events;
/// with `fields`, also each result's 3-D field. `threads` as FileSource::replay (0 = every core);
/// the results are bit for bit the same for any value.
[[nodiscard]] std::vector<RrteResult> rrte_pass(const FileSource& src, const AnalysisRequest& req,
                                                std::vector<RrteField>* fields = nullptr,
                                                unsigned threads = 1);

/// Frames to evaluate: all of them when `windows` is empty, else those inside the windows
/// ("T0:T1", each checked against the run's span: ConfigError("--window") naming the run).
[[nodiscard]] std::vector<std::uint64_t> frames_of_windows(const FileSource& src,
                                                           const std::vector<std::string>& windows);

/// Index of the frame time nearest `t` (the earlier one on a tie), nullopt without frames.
[[nodiscard]] std::optional<std::size_t> nearest_frame(const std::vector<double>& times, double t);

} // namespace drumbeat::analyzer
