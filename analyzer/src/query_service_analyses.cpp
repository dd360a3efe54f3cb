// QueryService: the analysis ops (rrte, si) on cached runs.
#include "drumbeat/analyzer/analysis_request.hpp"
#include "drumbeat/analyzer/file_source.hpp"
#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/analyzer/particle_groups.hpp"
#include "drumbeat/analyzer/query_service.hpp"
#include "drumbeat/analyzer/service_error.hpp"

#include <chrono>
#include <fmt/format.h>

namespace drumbeat::analyzer {

using nlohmann::json;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The request's windows checked against the run's span, or the span itself.
std::vector<TimeWindow> windows_in_run(std::vector<TimeWindow> windows, const CachedRun& run,
                                       const std::string& name) {
    if (windows.empty()) {
        const TimeWindow span = run.span();
        if (!(span.t1 > span.t0)) {
            throw ServiceError(ServiceErrorCode::bad_request,
                               fmt::format("run '{}' spans no time ([{}, {}]); give a window", name,
                                           span.t0, span.t1));
        }
        return {span};
    }
    const TimeWindow span = run.span();
    for (std::size_t k = 0; k < windows.size(); ++k) {
        const TimeWindow& w = windows[k];
        if (!window_in_run(w, span)) {
            throw ServiceError(
                ServiceErrorCode::bad_request,
                fmt::format("{}: [{}, {}] lies outside run '{}', which spans [{}, {}) s; allowed: "
                            "{} <= t0 < t1 <= {}",
                            windows.size() == 1 ? std::string("/window")
                                                : fmt::format("/window/{}", k),
                            w.t0, w.t1, name, span.t0, span.t1, span.t0, span.t1));
        }
    }
    return windows;
}

/// The warning list of a reply: one line when the run file is incomplete.
json incomplete_warning(const CachedRun& run, const std::string& name) {
    json warnings = json::array();
    if (!run.complete()) {
        warnings.push_back(fmt::format("run '{}' is incomplete (/meta complete = 0: its writer "
                                       "was killed or stopped before the end); the result covers "
                                       "its {} events up to t = {} s",
                                       name, run.event_count(), run.end_time()));
    }
    return warnings;
}

} // namespace

json QueryService::op_rrte(const json& request) {
    const auto t_start = std::chrono::steady_clock::now();
    const RrteQuery q = parse_rrte_query(request, m_options.limits);
    bool hit = false;
    const auto run = load(q.run, hit);
    const double t_loaded = seconds_since(t_start);
    const schema::RunMeta& meta = run->meta();
    const std::vector<TimeWindow> windows = windows_in_run(q.windows, *run, q.run);
    std::vector<Grid> grids;
    for (const auto& spec : q.grids) {
        grids.emplace_back(spec, meta.drum_diameter, meta.drum_length);
    }
    check_grid_cells(grids, windows.size(), m_options.limits);
    const PairSelection selection(meta.pairs, q.pairs ? *q.pairs : default_pairs(meta), "/pairs");
    ParticleGroups particles(meta);
    json warnings = incomplete_warning(*run, q.run);
    for (const auto& g : grids) {
        if (auto w = g.size_warning(particles.media_diameter())) {
            warnings.push_back(*w);
        }
    }
    RegionAccumulator acc(grids, windows, selection, std::move(particles));
    // Binned on every core (CachedRun::replay); the sums are the same for any thread count.
    const std::uint64_t delivered = run->replay(acc, FileSource::kDefaultBatchRows, 0);
    std::vector<RrteResult> results;
    for (std::size_t g = 0; g < grids.size(); ++g) {
        for (std::size_t w = 0; w < windows.size(); ++w) {
            results.push_back(compute_rrte(acc.totals(g, w), grids[g], selection.names(),
                                           acc.particles().counted_total(), q.rrte));
        }
    }
    json maps = json::array();
    for (const auto& r : results) {
        maps.push_back(to_json(r));
    }
    return {{"run", q.run},
            {"results", std::move(maps)},
            {"warnings", std::move(warnings)},
            {"events_scanned", delivered},
            {"complete", run->complete()},
            {"cache", hit ? "hit" : "miss"},
            {"load_s", t_loaded},
            {"elapsed_s", seconds_since(t_start)}};
}

json QueryService::op_si(const json& request) {
    const auto t_start = std::chrono::steady_clock::now();
    const SiQuery q = parse_si_query(request, m_options.limits);
    bool hit = false;
    const auto run = load(q.run, hit);
    const std::vector<TimeWindow> windows = windows_in_run(q.windows, *run, q.run);
    const std::vector<std::size_t> frames = run->frames_in(windows);
    const ServiceLimits& l = m_options.limits;
    const double work = static_cast<double>(frames.size()) *
                        static_cast<double>(run->meta().particles.size()) *
                        static_cast<double>(q.acnn.repeats + 2);
    if (frames.size() > l.max_si_frames || work > l.max_si_work) {
        throw ServiceError(ServiceErrorCode::too_large,
                           fmt::format("si over {} frames x {} particles x {} repeats; allowed: "
                                       "at most {} frames and {:g} particle-evaluations",
                                       frames.size(), run->meta().particles.size(), q.acnn.repeats,
                                       l.max_si_frames, l.max_si_work));
    }
    const AcnnIndex acnn(run->meta(), q.acnn);
    json series = json::array();
    for (const std::size_t k : frames) {
        const AcnnResult r = acnn.evaluate(run->frames()[k]);
        if (q.profile) {
            series.push_back(to_json(r));
        } else {
            series.push_back({{"time", r.time}, {"si", r.si ? json(*r.si) : json(nullptr)}});
        }
    }
    json wins = json::array();
    for (const auto& w : windows) {
        wins.push_back({w.t0, w.t1});
    }
    return {{"run", q.run},
            {"method", q.acnn.method == AcnnMethod::r1 ? "r1" : "r2"},
            {"windows", std::move(wins)},
            {"frames", std::move(series)},
            {"complete", run->complete()},
            {"warnings", incomplete_warning(*run, q.run)},
            {"cache", hit ? "hit" : "miss"},
            {"elapsed_s", seconds_since(t_start)}};
}

} // namespace drumbeat::analyzer
