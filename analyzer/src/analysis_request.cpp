#include "drumbeat/analyzer/analysis_request.hpp"

#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>

namespace drumbeat::analyzer {

namespace {

constexpr const char* kGridHelp =
    "allowed: N or NxNxN' with positive integers (e.g. 20 or 20x20x10; with --cylindrical "
    "rings x sectors x layers, e.g. 10x36x20)";

std::optional<int> parse_positive(std::string_view s) {
    int v = 0;
    const auto* end = s.data() + s.size();
    const auto [ptr, ec] = std::from_chars(s.data(), end, v);
    if (s.empty() || ec != std::errc{} || ptr != end || v < 1) {
        return std::nullopt;
    }
    return v;
}

std::optional<double> parse_double(std::string_view s) {
    double v = 0.0;
    const auto* end = s.data() + s.size();
    const auto [ptr, ec] = std::from_chars(s.data(), end, v);
    if (s.empty() || ec != std::errc{} || ptr != end || !std::isfinite(v)) {
        return std::nullopt;
    }
    return v;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
    std::vector<std::string_view> out;
    std::size_t start = 0;
    while (true) {
        const std::size_t at = s.find(sep, start);
        out.push_back(s.substr(start, at == std::string_view::npos ? s.npos : at - start));
        if (at == std::string_view::npos) {
            return out;
        }
        start = at + 1;
    }
}

std::vector<std::string> pair_names(const schema::PairTable& table) {
    std::vector<std::string> names;
    for (const auto& e : table.entries()) {
        names.push_back(e.name);
    }
    return names;
}

} // namespace

std::string to_string(OutputFormat f) {
    switch (f) {
    case OutputFormat::json:
        return "json";
    case OutputFormat::csv:
        return "csv";
    case OutputFormat::h5:
        return "h5";
    case OutputFormat::text:
        return "text";
    }
    return "json";
}

OutputFormat parse_format(std::string_view text, const std::vector<OutputFormat>& allowed) {
    std::vector<std::string> names;
    for (const auto f : allowed) {
        names.push_back(to_string(f));
        if (text == names.back()) {
            return f;
        }
    }
    throw ConfigError(
        "--format", fmt::format("unknown format '{}'; allowed: {}", text, fmt::join(names, ", ")));
}

GridSpec parse_grid(std::string_view text, bool cylindrical) {
    const auto parts = split(text, 'x');
    std::vector<int> v;
    for (const auto p : parts) {
        const auto n = parse_positive(p);
        if (!n) {
            throw ConfigError("--grid", fmt::format("bad grid '{}'; {}", text, kGridHelp));
        }
        v.push_back(*n);
    }
    if (v.size() != 1 && v.size() != 3) {
        throw ConfigError("--grid", fmt::format("bad grid '{}'; {}", text, kGridHelp));
    }
    GridSpec spec;
    spec.kind = cylindrical ? GridKind::cylindrical : GridKind::cartesian;
    spec.n = v[0];
    if (v.size() == 3) {
        if (cylindrical) {
            spec.n_theta = v[1];
        } else if (v[1] != v[0]) {
            throw ConfigError("--grid", fmt::format("bad grid '{}': the cross-section is N x N "
                                                    "(the two first numbers must agree); {}",
                                                    text, kGridHelp));
        }
        spec.axial = v[2];
    }
    const double n_j = cylindrical ? (spec.n_theta > 0 ? spec.n_theta : 4.0 * spec.n) : spec.n;
    if (spec.axial && static_cast<double>(spec.n) * n_j * *spec.axial > kMaxGridCells) {
        throw ConfigError("--grid",
                          fmt::format("grid '{}' has more than {} cells", text, kMaxGridCells));
    }
    return spec;
}

TimeWindow parse_window(std::string_view text) {
    const auto parts = split(text, ':');
    std::optional<double> t0;
    std::optional<double> t1;
    if (parts.size() == 2) {
        t0 = parse_double(parts[0]);
        t1 = parse_double(parts[1]);
    }
    if (!t0 || !t1) {
        throw ConfigError("--window", fmt::format("bad window '{}'; allowed: T0:T1 in seconds "
                                                  "(e.g. 2:4), the half-open [T0, T1)",
                                                  text));
    }
    if (!(*t1 > *t0)) {
        throw ConfigError("--window", fmt::format("bad window '{}': T1 must be greater than T0 "
                                                  "(the window is [T0, T1))",
                                                  text));
    }
    return {*t0, *t1};
}

bool window_in_run(const TimeWindow& w, const TimeWindow& span) {
    // A run of duration D ends at n·Δt, up to Δt/2 away from D, so `--window 1:2` must be accepted
    // on a "2 s" run that ended at 1.999998 s: the window may pass the run's ends by 0.1 % of its
    // span (the energy of that sliver is zero; RRTE normalised by the window is low by <= 0.1 %).
    const double tol = std::max(1e-9 * std::max({1.0, std::fabs(span.t0), std::fabs(span.t1)}),
                                1e-3 * (span.t1 - span.t0));
    return !(w.t0 < span.t0 - tol || w.t1 > span.t1 + tol);
}

void check_window_in_run(const TimeWindow& w, const TimeWindow& span, std::string_view run) {
    if (!window_in_run(w, span)) {
        throw ConfigError("--window",
                          fmt::format("window {}:{} lies outside the run {} which spans "
                                      "[{}, {}); allowed: {} <= T0 < T1 <= {}",
                                      w.t0, w.t1, run, span.t0, span.t1, span.t0, span.t1));
    }
}

std::string default_pairs(const schema::RunMeta& meta) {
    std::vector<std::string> out;
    for (const auto& e : meta.pairs.entries()) {
        if (e.first < 0 || e.second < 0 ||
            static_cast<std::size_t>(std::max(e.first, e.second)) >= meta.species.size()) {
            continue;
        }
        const auto& a = meta.species[static_cast<std::size_t>(e.first)].role;
        const auto& b = meta.species[static_cast<std::size_t>(e.second)].role;
        if ((a == "media" && b == "abrasive") || (a == "abrasive" && b == "media")) {
            out.push_back(e.name);
        }
    }
    if (out.empty()) {
        throw ConfigError("--pairs", fmt::format("this run has no media-abrasive pair to use by "
                                                 "default; give --pairs; this run has: {}",
                                                 fmt::join(pair_names(meta.pairs), ", ")));
    }
    return fmt::format("{}", fmt::join(out, ","));
}

AnalysisRequest resolve(const AnalysisOptions& o, const schema::RunMeta& meta,
                        const TimeWindow& span, std::string_view run,
                        const std::vector<OutputFormat>& formats) {
    AnalysisRequest r;
    r.format = parse_format(o.format, formats);
    r.out = o.out;
    if (r.format == OutputFormat::h5 && r.out.empty()) {
        throw ConfigError("--out", "--format h5 needs --out FILE (HDF5 is not written to stdout)");
    }
    if (o.grids.empty()) {
        GridSpec spec;
        spec.kind = o.cylindrical ? GridKind::cylindrical : GridKind::cartesian;
        spec.n = kDefaultGrid;
        r.grids.push_back(spec);
    }
    for (const auto& g : o.grids) {
        r.grids.push_back(parse_grid(g, o.cylindrical));
    }
    for (const auto& spec : r.grids) {
        const Grid grid(spec, meta.drum_diameter, meta.drum_length); // validates
        if (grid.cell_count() > kMaxGridCells) {
            throw ConfigError("--grid",
                              fmt::format("grid {} has {} cells; allowed: at most {}", spec.label(),
                                          grid.cell_count(), kMaxGridCells));
        }
    }
    if (o.windows.empty()) {
        if (!(span.t1 > span.t0)) {
            throw ConfigError("--window", fmt::format("the run {} spans no time ([{}, {})); "
                                                      "nothing to analyse",
                                                      run, span.t0, span.t1));
        }
        r.windows.push_back(span);
    }
    for (const auto& w : o.windows) {
        r.windows.push_back(parse_window(w));
        check_window_in_run(r.windows.back(), span, run);
    }
    r.pair_list = o.pairs.empty() ? default_pairs(meta) : o.pairs;
    r.pair_names = PairSelection(meta.pairs, r.pair_list).names();
    r.rrte.normalize = parse_normalize(o.normalize);
    r.rrte.time_norm = parse_time_norm(o.time_norm);
    if (!(o.min_particles > 0.0) || !std::isfinite(o.min_particles)) {
        throw ConfigError(
            "--min-particles",
            fmt::format("bad value {}; allowed: a number > 0 (particles)", o.min_particles));
    }
    r.rrte.min_particles = o.min_particles;
    return r;
}

} // namespace drumbeat::analyzer
