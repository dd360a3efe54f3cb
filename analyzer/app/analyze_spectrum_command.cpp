/// drumbeat-analyze spectrum: energy histograms with log bins chosen at analysis time, per pair
/// type and window, and the paper's Monte Carlo estimator as an option (docs/DESIGN.md §6).
#include "analyze_options.hpp"
#include "commands.hpp"
#include "drumbeat/analyzer/energy_spectrum.hpp"
#include "drumbeat/analyzer/monte_carlo_estimator.hpp"
#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/schema/error.hpp"

#include <chrono>
#include <fmt/format.h>
#include <memory>
#include <sstream>

namespace drumbeat::analyzer::app {

namespace {

struct SpectrumArgs {
    std::string run;
    AnalysisOptions options;
    int bins = 60;
    double e_min = 1e-12;
    double e_max = 1.0;
    std::string estimator = "exact";
    std::uint64_t samples = 1000;
    std::uint64_t seed = 1;
    std::string cells; ///< --cells: index ranges of the first grid, "" = everywhere
};

/// "A:B" (half-open) or "*" for one axis of n cells; ConfigError("--cells") otherwise.
std::pair<int, int> parse_range(const std::string& part, int n, const char* axis,
                                const std::string& spec) {
    if (part == "*") {
        return {0, n};
    }
    int a = 0;
    int b = 0;
    char colon = 0;
    std::istringstream in(part);
    if (!(in >> a >> colon >> b) || colon != ':' || !in.eof() || a < 0 || b > n || a >= b) {
        throw ConfigError("--cells", fmt::format("bad range '{}' along {} in '{}'; allowed: A:B "
                                                 "with 0 <= A < B <= {} (cell indices, half-open) "
                                                 "or *",
                                                 part, axis, spec, n));
    }
    return {a, b};
}

/// The cells of `grid` named by "I0:I1,J0:J1,K0:K1" (each part may be "*").
RegionFilter parse_cells(const std::string& spec, const Grid& grid) {
    std::vector<std::string> parts;
    std::string part;
    std::istringstream in(spec);
    while (std::getline(in, part, ',')) {
        parts.push_back(part);
    }
    if (parts.size() != 3) {
        throw ConfigError("--cells", fmt::format("bad region '{}'; allowed: I0:I1,J0:J1,K0:K1 "
                                                 "(cell index ranges of the first --grid, "
                                                 "half-open, * for all), e.g. *,*,0:2",
                                                 spec));
    }
    const auto [i0, i1] = parse_range(parts[0], grid.n_i(), "i", spec);
    const auto [j0, j1] = parse_range(parts[1], grid.n_j(), "j", spec);
    const auto [k0, k1] = parse_range(parts[2], grid.n_z(), "z", spec);
    RegionFilter r{grid, {}};
    for (int i = i0; i < i1; ++i) {
        for (int j = j0; j < j1; ++j) {
            for (int k = k0; k < k1; ++k) {
                r.cells.push_back(grid.index(i, j, k));
            }
        }
    }
    return r;
}

void run_spectrum(const SpectrumArgs& a) {
    const auto src = open_run(a.run);
    const auto& meta = src.meta();
    const auto req = resolve(a.options, meta, src.span(), src.path().string(),
                             {OutputFormat::json, OutputFormat::csv, OutputFormat::h5});
    if (a.estimator != "exact" && a.estimator != "mc") {
        throw ConfigError("--estimator",
                          fmt::format("unknown estimator '{}'; allowed: exact, mc", a.estimator));
    }
    const bool mc = a.estimator == "mc";
    if (mc && (a.samples < 1 || a.samples > kMaxMonteCarloSamples)) {
        throw ConfigError("--samples", fmt::format("{} samples per region; allowed: 1..{}",
                                                   a.samples, kMaxMonteCarloSamples));
    }
    const LogBins bins(a.e_min, a.e_max, a.bins);
    const PairSelection pairs(meta.pairs, req.pair_list);
    std::vector<EnergySpectrum> spectra;
    std::vector<MonteCarloEstimator> estimators;
    const Grid grid(req.grids.front(), meta.drum_diameter, meta.drum_length);
    std::optional<RegionFilter> region;
    if (!a.cells.empty()) {
        region = parse_cells(a.cells, grid);
    }
    for (const auto& w : req.windows) {
        spectra.emplace_back(meta.pairs, pairs, bins, w, region);
        if (mc) {
            estimators.emplace_back(grid, w, pairs);
        }
    }
    src.for_each_event_batch(req.windows, [&](const schema::EventBatch& b) {
        for (auto& s : spectra) {
            s.add(b);
        }
        for (auto& e : estimators) {
            e.add(b);
        }
    });
    nlohmann::json out = nlohmann::json::array();
    std::ostringstream csv;
    csv << "pair,window,bin,e_lo,e_hi,count,energy\n";
    for (std::size_t w = 0; w < spectra.size(); ++w) {
        const auto& win = req.windows[w];
        auto j = to_json(spectra[w]);
        j["run"] = meta.run_id;
        j["window"] = {win.t0, win.t1};
        j["pairs"] = pairs.names();
        j["bins"] = a.bins;
        j["emin"] = a.e_min;
        j["emax"] = a.e_max;
        j["estimator"] = a.estimator;
        j["complete"] = src.reader().complete();
        if (region) {
            j["region"] = {{"grid", grid.spec().label()},
                           {"cells", a.cells},
                           {"cell_count", region->cells.size()}};
        }
        if (mc) {
            const auto t0 = std::chrono::steady_clock::now();
            const auto r = estimators[w].estimate(a.samples, a.seed);
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            j["monte_carlo"] = {{"grid", {{"n", grid.n_i()}, {"axial", grid.n_z()}}},
                                {"samples_per_region", r.samples_per_region},
                                {"seed", r.seed},
                                {"exact", r.exact},
                                {"estimate", r.estimate},
                                {"standard_error", r.standard_error},
                                {"seconds", seconds}};
        }
        const std::string wl = fmt::format("{}:{}", win.t0, win.t1);
        for (const auto& h : spectra[w].histograms()) {
            for (int b = 0; b < bins.bins(); ++b) {
                const auto k = static_cast<std::size_t>(b);
                csv << fmt::format("{},{},{},{:.17g},{:.17g},{},{:.17g}\n", h.pair, wl, b,
                                   bins.edge(b), bins.edge(b + 1), h.counts[k], h.energy[k]);
            }
        }
        out.push_back(std::move(j));
    }
    if (req.format == OutputFormat::csv) {
        emit(csv.str(), req.out);
    } else {
        emit_result(out.size() == 1 ? out[0] : out, req.format, req.out);
    }
}

} // namespace

void add_spectrum_command(CLI::App& app) {
    auto a = std::make_shared<SpectrumArgs>();
    auto* sub = app.add_subcommand("spectrum", "histograms of event energies (log bins) per pair "
                                               "type and window; Monte Carlo estimator option");
    sub->add_option("run", a->run, "run file (HDF5)")->required();
    sub->add_option("--bins", a->bins, "number of log bins B (default 60)");
    sub->add_option("--emin", a->e_min, "lower edge of the first bin, J (default 1e-12)");
    sub->add_option("--emax", a->e_max, "upper edge of the last bin, J (default 1)");
    sub->add_option("--estimator", a->estimator,
                    "exact (default) or mc (the paper's Monte "
                    "Carlo estimate of the regional energy)");
    sub->add_option("--samples", a->samples, "mc: draws per region K (default 1000)")
        ->check(unsigned_integer(1, kMaxMonteCarloSamples));
    sub->add_option("--seed", a->seed, "mc: seed (default 1)")->check(unsigned_integer());
    sub->add_option("--cells", a->cells,
                    "only events in these cells of the first --grid: I0:I1,J0:J1,K0:K1 "
                    "(half-open index ranges, * = all), e.g. '*,*,0:2' for the first two "
                    "axial slabs");
    add_common_options(*sub, a->options, opt::grid | opt::window | opt::pairs | opt::output,
                       "json|csv|h5");
    sub->callback([a] { run_spectrum(*a); });
}

} // namespace drumbeat::analyzer::app
