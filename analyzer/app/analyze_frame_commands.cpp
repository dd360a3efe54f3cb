/// drumbeat-analyze si, lacey and timeseries: analyses of the frames (docs/DESIGN.md §6–§7).
#include "analyze_options.hpp"
#include "commands.hpp"
#include "drumbeat/analyzer/acnn_index.hpp"
#include "drumbeat/analyzer/file_analyses.hpp"
#include "drumbeat/analyzer/lacey_index.hpp"
#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/analyzer/particle_groups.hpp"
#include "drumbeat/analyzer/region_accumulator.hpp"
#include "drumbeat/analyzer/rrte.hpp"
#include "drumbeat/schema/error.hpp"

#include <cmath>
#include <fmt/format.h>
#include <map>
#include <memory>
#include <sstream>

namespace drumbeat::analyzer::app {

namespace {

const std::vector<OutputFormat> kTableFormats{OutputFormat::json, OutputFormat::csv,
                                              OutputFormat::h5};

struct FrameArgs {
    std::string run;
    AnalysisOptions options;
    std::string grid = "20";
    std::string method = "r1";
    std::optional<int> slabs;
    int repeats = 20;
    std::uint64_t seed = 20210716;
    int n_min = 5;
    std::optional<double> width;
    std::optional<double> step;
};

AcnnMethod parse_method(const std::string& m) {
    if (m == "r1") {
        return AcnnMethod::r1;
    }
    if (m == "r2") {
        return AcnnMethod::r2;
    }
    throw ConfigError("--method", fmt::format("unknown method '{}'; allowed: r1, r2", m));
}

AcnnOptions acnn_options(const FrameArgs& a) {
    AcnnOptions o;
    o.method = parse_method(a.method);
    o.grid = parse_grid(a.grid, false);
    if (a.slabs) {
        if (*a.slabs < 1) {
            throw ConfigError("--slabs",
                              fmt::format("bad value {}; allowed: an integer >= 1", *a.slabs));
        }
        o.grid.axial = *a.slabs;
    }
    o.repeats = a.repeats;
    o.seed = a.seed;
    return o;
}

void run_si(const FrameArgs& a) {
    const auto format = parse_format(a.options.format, kTableFormats);
    const auto src = open_run(a.run);
    const AcnnIndex acnn(src.meta(), acnn_options(a));
    nlohmann::json frames = nlohmann::json::array();
    std::ostringstream csv;
    csv << "time,si,l_now,l_seg,l_mix";
    for (int k = 0; k < acnn.grid().n_z(); ++k) {
        csv << ",phi_" << k;
    }
    csv << '\n';
    for (const auto k : selected_frames(src, a.options)) {
        const auto r = acnn.evaluate(src.reader().read_frame(k));
        frames.push_back(to_json(r));
        csv << fmt::format("{:.17g},{},{:.17g},{:.17g},{:.17g}", r.time, csv_value(r.si), r.l_now,
                           r.l_seg, r.l_mix);
        for (const auto& phi : r.media_fraction) {
            csv << ',' << csv_value(phi);
        }
        csv << '\n';
    }
    if (format == OutputFormat::csv) {
        emit(csv.str(), a.options.out);
        return;
    }
    emit_result(nlohmann::json{{"run", src.meta().run_id},
                               {"method", a.method},
                               {"slabs", acnn.grid().n_z()},
                               {"grid", {{"n", acnn.grid().n_i()}, {"axial", acnn.grid().n_z()}}},
                               {"repeats", a.repeats},
                               {"seed", a.seed},
                               {"orientation", "1 = segregated, 0 = mixed"},
                               {"frames", frames},
                               {"complete", src.reader().complete()}},
                format, a.options.out);
}

void run_lacey(const FrameArgs& a) {
    const auto format = parse_format(a.options.format, kTableFormats);
    const auto src = open_run(a.run);
    if (a.n_min < 1) {
        throw ConfigError("--min-particles",
                          fmt::format("bad value {}; allowed: an integer >= 1", a.n_min));
    }
    LaceyOptions o;
    o.grid = parse_grid(a.grid, a.options.cylindrical);
    o.n_min = static_cast<std::size_t>(a.n_min);
    const LaceyIndex lacey(src.meta(), o);
    warn_grid_sizes({lacey.grid()}, ParticleGroups(src.meta()).media_diameter());
    nlohmann::json frames = nlohmann::json::array();
    std::ostringstream csv;
    csv << "time,drum";
    for (int k = 0; k < lacey.grid().n_z(); ++k) {
        csv << ",section_" << k;
    }
    csv << '\n';
    for (const auto k : selected_frames(src, a.options)) {
        const auto r = lacey.evaluate(src.reader().read_frame(k));
        frames.push_back(to_json(r));
        csv << fmt::format("{:.17g},{}", r.time, csv_value(r.drum.index));
        for (const auto& s : r.sections) {
            csv << ',' << csv_value(s.index);
        }
        csv << '\n';
    }
    if (format == OutputFormat::csv) {
        emit(csv.str(), a.options.out);
        return;
    }
    const auto& g = lacey.grid();
    emit_result(
        nlohmann::json{{"run", src.meta().run_id},
                       {"grid",
                        {{"n", g.n_i()},
                         {"axial", g.n_z()},
                         {"kind", g.kind() == GridKind::cartesian ? "cartesian" : "cylindrical"}}},
                       {"n_min", a.n_min},
                       {"frames", frames},
                       {"complete", src.reader().complete()}},
        format, a.options.out);
}

void run_timeseries(const FrameArgs& a) {
    const auto format = parse_format(a.options.format, kTableFormats);
    const auto src = open_run(a.run);
    const auto& meta = src.meta();
    const auto span = src.span();
    if (!a.width || !a.step) {
        throw ConfigError(a.width ? "--step" : "--width",
                          "timeseries needs --width W and --step S (s, both > 0)");
    }
    const auto windows = sliding_windows(span.t0, span.t1, *a.width, *a.step, 100'000);
    const std::string pair_list = a.options.pairs.empty() ? default_pairs(meta) : a.options.pairs;
    const PairSelection pairs(meta.pairs, pair_list);
    const auto time_norm = parse_time_norm(a.options.time_norm);
    GridSpec whole;
    whole.n = 1;
    whole.axial = 1;
    RegionAccumulator acc({Grid(whole, meta.drum_diameter, meta.drum_length)}, windows, pairs,
                          ParticleGroups(meta));
    src.for_each_event_batch(windows, [&](const schema::EventBatch& b) { acc.add(b); });
    const auto series = total_rrte_series(acc, 0, time_norm);
    // SI at the frame nearest each window's centre (each frame evaluated once).
    const AcnnIndex acnn(meta, acnn_options(a));
    const auto& ft = src.frame_times();
    std::map<std::size_t, AcnnResult> si_at;
    nlohmann::json points = to_json(series);
    std::ostringstream csv;
    csv << "t0,t1,t,events,energy,total_rrte,si,si_time\n";
    for (std::size_t k = 0; k < series.size(); ++k) {
        const double centre = 0.5 * (series[k].window.t0 + series[k].window.t1);
        std::optional<AcnnResult> r;
        if (const auto nearest = nearest_frame(ft, centre)) {
            const auto f = *nearest;
            if (!si_at.contains(f)) {
                si_at.emplace(f, acnn.evaluate(src.reader().read_frame(f)));
            }
            r = si_at.at(f);
        }
        points[k]["si"] = r && r->si ? nlohmann::json(*r->si) : nullptr;
        points[k]["si_time"] = r ? nlohmann::json(r->time) : nullptr;
        csv << fmt::format("{:.17g},{:.17g},{:.17g},{},{:.17g},{},{},{}\n", series[k].window.t0,
                           series[k].window.t1, centre, series[k].events, series[k].energy,
                           csv_value(series[k].total_rrte), csv_value(r ? r->si : std::nullopt),
                           csv_value(r ? std::optional<double>(r->time) : std::nullopt));
    }
    if (format == OutputFormat::csv) {
        emit(csv.str(), a.options.out);
        return;
    }
    emit_result(nlohmann::json{{"run", meta.run_id},
                               {"width", *a.width},
                               {"step", *a.step},
                               {"pairs", pairs.names()},
                               {"time_norm", to_string(time_norm)},
                               {"particles", acc.particles().counted_total()},
                               {"si_method", a.method},
                               {"points", points},
                               {"complete", src.reader().complete()}},
                format, a.options.out);
}

CLI::App* frame_command(CLI::App& app, const char* name, const char* help,
                        std::shared_ptr<FrameArgs>& a) {
    a = std::make_shared<FrameArgs>();
    auto* sub = app.add_subcommand(name, help);
    sub->add_option("run", a->run, "run file (HDF5)")->required();
    return sub;
}

void add_acnn_options(CLI::App& sub, FrameArgs& a) {
    sub.add_option("--method", a.method, "ACNN distance r1 (slab-weighted, default) or r2");
    sub.add_option("--slabs", a.slabs, "N' axial slabs (default round(L*N/D) of --grid)");
    sub.add_option("--repeats", a.repeats, "random relabellings for L_mix (default 20)");
    sub.add_option("--seed", a.seed, "seed of the relabellings (default 20210716)")
        ->check(unsigned_integer());
}

} // namespace

void add_si_command(CLI::App& app) {
    std::shared_ptr<FrameArgs> a;
    auto* sub = frame_command(app, "si",
                              "ACNN segregation index SI(t) per frame (1 = "
                              "segregated) and the axial media-fraction profile",
                              a);
    sub->add_option("--grid", a->grid,
                    "grid N or NxNxN' for the slabs and R2 columns "
                    "(default 20)");
    add_acnn_options(*sub, *a);
    add_common_options(*sub, a->options, opt::window | opt::output, "json|csv|h5");
    sub->callback([a] { run_si(*a); });
}

void add_lacey_command(CLI::App& app) {
    std::shared_ptr<FrameArgs> a;
    auto* sub = frame_command(app, "lacey",
                              "Lacey mixing index per frame, whole drum and per "
                              "radial section (z layer)",
                              a);
    sub->add_option("--grid", a->grid, "grid N or NxNxN' (default 20)");
    sub->add_flag("--cylindrical", a->options.cylindrical, "cylindrical (r, theta, z) cells");
    sub->add_option("--min-particles", a->n_min,
                    "n_min: cells with fewer particles are "
                    "ignored (default 5)");
    add_common_options(*sub, a->options, opt::window | opt::output, "json|csv|h5");
    sub->callback([a] { run_lacey(*a); });
}

void add_timeseries_command(CLI::App& app) {
    std::shared_ptr<FrameArgs> a;
    auto* sub = frame_command(app, "timeseries",
                              "total RRTE per sliding window and SI at the "
                              "window centre (the paper's Fig. 9)",
                              a);
    sub->add_option("--width", a->width, "window width W (s)")->required();
    sub->add_option("--step", a->step, "step S between window starts (s)")->required();
    sub->add_option("--grid", a->grid, "grid of the SI slabs (default 20)");
    add_acnn_options(*sub, *a);
    add_common_options(*sub, a->options, opt::pairs | opt::time_norm | opt::output, "json|csv|h5");
    sub->callback([a] { run_timeseries(*a); });
}

} // namespace drumbeat::analyzer::app
