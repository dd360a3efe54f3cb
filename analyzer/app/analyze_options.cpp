#include "analyze_options.hpp"

#include "drumbeat/analyzer/file_analyses.hpp"
#include "drumbeat/analyzer/json_h5_output.hpp"
#include "drumbeat/analyzer/output_file.hpp"
#include "drumbeat/schema/error.hpp"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <limits>

namespace drumbeat::analyzer::app {

CLI::Validator unsigned_integer(std::uint64_t lo, std::uint64_t hi) {
    return CLI::Validator(
        [lo, hi](const std::string& text) {
            std::uint64_t value = 0;
            const char* end = text.data() + text.size();
            const auto [ptr, ec] = std::from_chars(text.data(), end, value);
            if (text.empty() || ec != std::errc() || ptr != end || value < lo || value > hi) {
                return fmt::format("'{}' is not a decimal integer in range; allowed: {}..{}", text,
                                   lo, hi);
            }
            return std::string();
        },
        "UINT");
}

CLI::Validator output_path() {
    return CLI::Validator(
        [](const std::string& text) {
            namespace fs = std::filesystem;
            if (text.empty()) {
                return std::string(); // stdout
            }
            std::error_code ec;
            const fs::path path(text);
            if (fs::is_directory(path, ec)) {
                return fmt::format("{} is a folder; allowed: a file path", text);
            }
            const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
            if (!fs::is_directory(folder, ec)) {
                return fmt::format("the folder {} does not exist; allowed: a file in an existing "
                                   "folder",
                                   folder.string());
            }
            return std::string();
        },
        "FILE");
}

void add_common_options(CLI::App& sub, AnalysisOptions& o, unsigned which,
                        const std::string& formats) {
    if ((which & opt::grid) != 0) {
        sub.add_option("--grid", o.grids,
                       "grid N or NxNxN' (repeatable; default 20, N' = round(L*N/D)); with "
                       "--cylindrical rings x sectors x layers")
            ->type_name("SPEC");
        sub.add_flag("--cylindrical", o.cylindrical, "cylindrical (r, theta, z) grids");
    }
    if ((which & opt::window) != 0) {
        sub.add_option("--window", o.windows,
                       "time window T0:T1 in s, half-open [T0, T1) (repeatable; default the "
                       "whole run)")
            ->type_name("T0:T1");
    }
    if ((which & opt::pairs) != 0) {
        sub.add_option("--pairs", o.pairs,
                       "pair types, comma separated, or 'all' (default: the run's "
                       "media-abrasive pair)")
            ->type_name("LIST")
            ->check(
                [](const std::string& v) {
                    // Given empty (an unset shell variable) it used to mean the default pair.
                    return v.empty() ? std::string("empty; allowed: pair types, comma "
                                                   "separated (e.g. abrasive-media), or 'all'; "
                                                   "leave --pairs out for the run's "
                                                   "media-abrasive pair")
                                     : std::string();
                },
                "LIST");
    }
    if ((which & opt::normalize) != 0) {
        sub.add_option("--normalize", o.normalize,
                       "particle normalisation region|run|none (default region)")
            ->type_name("MODE");
        sub.add_option("--min-particles", o.min_particles,
                       "region normalisation: cells with fewer time-averaged particles are "
                       "null (default 1)")
            ->type_name("X");
    }
    if ((which & opt::time_norm) != 0) {
        sub.add_option("--time-norm", o.time_norm,
                       "time normalisation duration|frames (default duration: W per particle)")
            ->type_name("MODE");
    }
    if ((which & opt::output) != 0) {
        sub.add_option("--format", o.format, "output format " + formats + " (default json)")
            ->type_name("FMT");
        sub.add_option("--out", o.out, "output file (default stdout)")
            ->type_name("FILE")
            ->check(output_path());
    }
}

void emit(const std::string& text, const std::string& out) {
    if (out.empty()) {
        std::cout << text;
        std::cout.flush();
        if (!std::cout) {
            throw IoError("cannot write to stdout");
        }
        return;
    }
    OutputFile file(out);
    std::ofstream f(file.temp_path(), std::ios::binary | std::ios::trunc);
    if (!f) {
        throw IoError(
            fmt::format("cannot create output file {} (in {})", out, file.temp_path().string()));
    }
    f << text;
    f.close();
    if (!f) {
        throw IoError(
            fmt::format("cannot write output file {} ({} bytes; disk full?)", out, text.size()));
    }
    file.commit();
}

void emit(const nlohmann::json& j, const std::string& out) {
    emit(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n", out);
}

void emit_result(const nlohmann::json& j, OutputFormat format, const std::string& out) {
    if (format != OutputFormat::h5) {
        emit(j, out);
        return;
    }
    if (out.empty()) {
        throw ConfigError("--out", "--format h5 needs --out FILE (HDF5 is not written to stdout)");
    }
    OutputFile file(out);
    JsonH5Output::write(file.temp_path(), j);
    file.commit();
}

FileSource open_run(const std::string& path) {
    auto src = FileSource::open(path);
    if (!src.reader().complete()) {
        std::cerr << fmt::format("drumbeat-analyze: warning: run {} is incomplete (/meta complete "
                                 "= 0: its writer was killed or stopped before the end); the "
                                 "results cover its {} events up to t = {} s and say "
                                 "\"complete\": false\n",
                                 path, src.reader().event_count(), src.reader().end_time());
    }
    return src;
}

void mark_complete(nlohmann::json& result, bool complete) {
    if (result.is_array()) {
        for (auto& r : result) {
            mark_complete(r, complete);
        }
    } else if (result.is_object()) {
        result["complete"] = complete;
    }
}

void warn_grid_sizes(const std::vector<Grid>& grids, double media_diameter) {
    for (const auto& g : grids) {
        if (const auto w = g.size_warning(media_diameter)) {
            std::cerr << "drumbeat-analyze: warning: " << *w << "\n";
        }
    }
}

void warn_windows(const std::vector<TimeWindow>& windows, const FileSource& src,
                  bool region_normalised) {
    const double segment = src.meta().segment_interval;
    for (const auto& w : windows) {
        if (segment > 0 && w.duration() < segment) {
            std::cerr << fmt::format("drumbeat-analyze: warning: window [{}, {}) is {:.3g} s long, "
                                     "shorter than the run's segment interval {} s: events carry "
                                     "the energy of up to one segment interval, so this window "
                                     "sees a biased few; use windows of several intervals\n",
                                     w.t0, w.t1, w.duration(), segment);
        }
        if (region_normalised && src.frames_in({w}).empty()) {
            std::cerr << fmt::format("drumbeat-analyze: warning: window [{}, {}) holds no frame "
                                     "(frames every {} s): the region normalisation is undefined "
                                     "and every map value is null; use a window holding frames or "
                                     "--normalize run\n",
                                     w.t0, w.t1, src.meta().frame_interval);
        }
    }
}

std::vector<Grid> make_grids(const std::vector<GridSpec>& specs, const schema::RunMeta& meta) {
    std::vector<Grid> grids;
    for (const auto& s : specs) {
        grids.emplace_back(s, meta.drum_diameter, meta.drum_length);
    }
    return grids;
}

std::vector<std::uint64_t> selected_frames(const FileSource& src, const AnalysisOptions& o) {
    return frames_of_windows(src, o.windows);
}

std::string csv_value(const std::optional<double>& v) {
    return v ? fmt::format("{:.17g}", *v) : std::string();
}

} // namespace drumbeat::analyzer::app
