#pragma once
/// @file analyze_options.hpp
/// Shared pieces of the drumbeat-analyze file subcommands: binding the common options of
/// docs/DESIGN.md §7 to a CLI11 subcommand, writing the output, warnings.
#include "drumbeat/analyzer/analysis_request.hpp"
#include "drumbeat/analyzer/file_source.hpp"
#include "drumbeat/analyzer/grid.hpp"

#include <CLI/CLI.hpp>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace drumbeat::analyzer::app {

/// Which common options a subcommand takes (bit mask).
namespace opt {
inline constexpr unsigned grid = 1u << 0;      ///< --grid (repeatable) and --cylindrical
inline constexpr unsigned window = 1u << 1;    ///< --window (repeatable)
inline constexpr unsigned pairs = 1u << 2;     ///< --pairs
inline constexpr unsigned normalize = 1u << 3; ///< --normalize and --min-particles
inline constexpr unsigned time_norm = 1u << 4; ///< --time-norm
inline constexpr unsigned output = 1u << 5;    ///< --format and --out
inline constexpr unsigned all = 0x3Fu;
} // namespace opt

/// An --out path checked before the work: not a folder, in a folder that exists (an analysis
/// that fails only when it writes its result loses the work; empty: stdout).
CLI::Validator output_path();
/// A check for an unsigned option (CLI11 reads "-1" as 2^64 - 1 and 2^64 as 2^64 - 1): the
/// text must be a decimal integer from `lo` to `hi`.
CLI::Validator unsigned_integer(std::uint64_t lo = 0,
                                std::uint64_t hi = std::numeric_limits<std::uint64_t>::max());

/// Adds the options named in `which` to `sub`, storing into `o`. `formats` is the help text of
/// --format ("json|csv|h5").
void add_common_options(CLI::App& sub, AnalysisOptions& o, unsigned which,
                        const std::string& formats);

/// Writes `text` to `out` or stdout when `out` is empty. A file is written whole or not at all
/// (OutputFile: a temporary name renamed at the end); IoError if it cannot be written.
void emit(const std::string& text, const std::string& out);
/// JSON compactly on one line, then a newline.
void emit(const nlohmann::json& j, const std::string& out);

/// A command's result: JSON through emit, or with --format h5 the same tree as HDF5
/// (JsonH5Output) in `out`, which must then be given (ConfigError "--out" otherwise); files are
/// written whole or not at all (OutputFile).
void emit_result(const nlohmann::json& j, OutputFormat format, const std::string& out);

/// Opens the run file `path` (FileSource::open); when it is incomplete (/meta complete = 0: a
/// killed or stopped run) says so on stderr, "drumbeat-analyze: warning: run … is incomplete".
[[nodiscard]] FileSource open_run(const std::string& path);

/// Sets "complete" in a result object, or in every object of a result array (the run file's
/// /meta complete, or the stream's completeness for `live`).
void mark_complete(nlohmann::json& result, bool complete);

/// "drumbeat-analyze: warning: …" on stderr for every grid whose cell size is outside 1.5–2 ×
/// the media diameter.
void warn_grid_sizes(const std::vector<Grid>& grids, double media_diameter);

/// "drumbeat-analyze: warning: …" on stderr for every window the run cannot resolve: one shorter
/// than the run's segment interval (an event carries the energy of up to one segment interval
/// before its time, so such a window sees a biased handful of segment ends), and, with the
/// region normalisation, one that holds no frame (every map value is then undefined).
void warn_windows(const std::vector<TimeWindow>& windows, const FileSource& src,
                  bool region_normalised);

/// Grids of the request for this run's drum.
[[nodiscard]] std::vector<Grid> make_grids(const std::vector<GridSpec>& specs,
                                           const schema::RunMeta& meta);

/// Frames to evaluate: all of them, or those inside the --window options (each checked against
/// the run's span: ConfigError naming the run otherwise).
[[nodiscard]] std::vector<std::uint64_t> selected_frames(const FileSource& src,
                                                         const AnalysisOptions& o);

/// CSV cell of a number (17 significant digits) or an empty cell.
[[nodiscard]] std::string csv_value(const std::optional<double>& v);

} // namespace drumbeat::analyzer::app
