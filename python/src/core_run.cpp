#include "core_run.hpp"

#include "convert.hpp"
#include "drumbeat/analyzer/analysis_request.hpp"
#include "drumbeat/analyzer/file_analyses.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_meta_json.hpp"

#include <fmt/format.h>
#include <limits>
#include <numbers>

namespace drumbeat::python {

namespace {

/// The windows as TimeWindows (each parsed and checked against the run), or the run's span.
std::vector<analyzer::TimeWindow> windows_of(const analyzer::FileSource& src,
                                             const Strings& windows) {
    std::vector<analyzer::TimeWindow> out;
    for (const auto& w : windows) {
        out.push_back(analyzer::parse_window(w));
        analyzer::check_window_in_run(out.back(), src.span(), src.path().string());
    }
    if (out.empty()) {
        out.push_back(src.span());
    }
    return out;
}

/// n + 1 equally spaced edges from lo to lo + n·step.
py::array_t<double> edges(double lo, double step, int n) {
    std::vector<double> e(static_cast<std::size_t>(n) + 1);
    for (int k = 0; k <= n; ++k) {
        e[static_cast<std::size_t>(k)] = lo + k * step;
    }
    return array_of(e);
}

py::dict rrte_dict(const analyzer::RrteResult& r, const schema::RunMeta& meta, bool complete) {
    auto j = analyzer::to_json(r);
    j["run"] = meta.run_id;
    j["complete"] = complete;
    py::dict d;
    py::array_t<bool> radial_mask;
    py::array_t<bool> axial_mask;
    d["radial"] = map_array(r.radial, &radial_mask);
    d["radial_undefined"] = radial_mask;
    d["axial"] = map_array(r.axial_map, &axial_mask);
    d["axial_undefined"] = axial_mask;
    d["total"] = or_nan(r.total_rrte);
    const double D = meta.drum_diameter;
    const bool cartesian = r.grid.kind == analyzer::GridKind::cartesian;
    d["kind"] = cartesian ? "cartesian" : "cylindrical";
    d["grid"] = r.grid.label();
    d["i_edges"] = cartesian ? edges(-0.5 * D, D / r.n, r.n) : edges(0.0, 0.5 * D / r.n, r.n);
    d["j_edges"] = cartesian ? edges(-0.5 * D, D / r.n_j, r.n_j)
                             : edges(0.0, 2.0 * std::numbers::pi / r.n_j, r.n_j);
    d["z_edges"] = edges(0.0, meta.drum_length / r.axial, r.axial);
    d["window"] = py::make_tuple(r.window.t0, r.window.t1);
    d["events"] = r.events;
    d["energy"] = r.energy;
    d["frames"] = r.frames;
    d["json"] = to_py(j);
    return d;
}

} // namespace

CoreRun::CoreRun(const std::string& path) : m_src(analyzer::FileSource::open(path)) {}

py::dict CoreRun::info() const {
    nlohmann::json j;
    {
        py::gil_scoped_release release;
        j = analyzer::run_info_json(m_src);
    }
    return to_py(j).cast<py::dict>();
}

py::dict CoreRun::meta() const {
    const auto& m = m_src.meta();
    py::dict d;
    d["path"] = m_src.path().string();
    d["run_id"] = m.run_id;
    py::list pairs;
    for (const auto& p : m.pairs.entries()) {
        pairs.append(p.name);
    }
    d["pairs"] = pairs;
    py::list species;
    for (const auto& s : m.species) {
        species.append(to_py(schema::species_to_json(s)));
    }
    d["species"] = species;
    const auto span = m_src.span();
    d["span"] = py::make_tuple(span.t0, span.t1);
    d["complete"] = m_src.reader().complete();
    d["particles"] = m.particles.size();
    d["events"] = m_src.reader().event_count();
    d["frame_times"] = array_of(m_src.frame_times());
    d["drum_diameter"] = m.drum_diameter;
    d["drum_length"] = m.drum_length;
    d["drum_speed"] = m.drum_speed;
    d["scene"] = m.scene_json;
    return d;
}

py::list CoreRun::rrte(const Strings& grids, const Strings& windows, const std::string& pairs,
                       const std::string& normalize, const std::string& time_norm,
                       double min_particles, bool cylindrical, unsigned threads) const {
    analyzer::AnalysisOptions o;
    o.grids = grids;
    o.windows = windows;
    o.pairs = pairs;
    o.normalize = normalize;
    o.time_norm = time_norm;
    o.min_particles = min_particles;
    o.cylindrical = cylindrical;
    const auto req = analyzer::resolve(o, m_src.meta(), m_src.span(), m_src.path().string(),
                                       {analyzer::OutputFormat::json});
    std::vector<analyzer::RrteResult> results;
    {
        py::gil_scoped_release release;
        results = analyzer::rrte_pass(m_src, req, nullptr, threads);
    }
    py::list out;
    for (const auto& r : results) {
        out.append(rrte_dict(r, m_src.meta(), m_src.reader().complete()));
    }
    return out;
}

py::dict CoreRun::events(const Strings& windows, const Strings& columns) const {
    namespace ec = schema::event_columns;
    schema::ColumnSet set = ec::time;
    for (const auto& c : columns) {
        if (c == "time") {
        } else if (c == "position") {
            set |= ec::position;
        } else if (c == "pair") {
            set |= ec::pair;
        } else if (c == "energy") {
            set |= ec::energy;
        } else if (c == "energy_parts") {
            set |= ec::energy_parts;
        } else if (c == "impact_speed") {
            set |= ec::impact_speed;
        } else if (c == "kind") {
            set |= ec::kind;
        } else if (c == "ids") {
            set |= ec::ids;
        } else {
            throw ConfigError("columns",
                              fmt::format("unknown column '{}'; allowed: time, position, "
                                          "pair, energy, energy_parts, impact_speed, "
                                          "kind, ids",
                                          c));
        }
    }
    const bool ids = (set & ec::ids) != 0 && m_src.reader().has_ids();
    const auto wins = windows_of(m_src, windows);
    const bool whole_file = windows.empty(); // every row, also those at the end time
    std::vector<double> time;
    std::vector<float> position;
    std::vector<std::uint8_t> pair;
    std::vector<std::uint8_t> kind;
    std::vector<float> energy;
    std::vector<float> normal;
    std::vector<float> tangential;
    std::vector<float> rolling;
    std::vector<float> speed;
    std::vector<std::uint32_t> id;
    {
        py::gil_scoped_release release;
        const auto collect = [&](const schema::EventBatch& b) {
            for (std::size_t k = 0; k < b.events.size(); ++k) {
                const auto& e = b.events[k];
                time.push_back(e.time);
                if ((set & ec::position) != 0) {
                    position.insert(position.end(), e.position, e.position + 3);
                }
                pair.push_back(e.pair);
                kind.push_back(static_cast<std::uint8_t>(e.kind));
                energy.push_back(e.energy());
                normal.push_back(e.energy_normal);
                tangential.push_back(e.energy_tangential);
                rolling.push_back(e.energy_rolling);
                speed.push_back(e.impact_speed);
                if (ids && k < b.ids.size()) {
                    id.push_back(b.ids[k].first);
                    id.push_back(b.ids[k].second);
                }
            }
        };
        if (whole_file) {
            const double inf = std::numeric_limits<double>::infinity();
            m_src.reader().for_each_batch(-inf, inf, analyzer::FileSource::kDefaultBatchRows,
                                          collect, set);
        } else {
            m_src.for_each_event_batch(wins, collect, set);
        }
    }
    const auto n = static_cast<py::ssize_t>(time.size());
    py::dict d;
    d["time"] = array_of(time);
    if ((set & ec::position) != 0) {
        d["position"] = array_of(position, {n, 3});
    }
    if ((set & ec::pair) != 0) {
        d["pair"] = array_of(pair);
    }
    if ((set & (ec::energy | ec::energy_parts)) != 0) {
        d["energy"] = array_of(energy);
    }
    if ((set & ec::energy_parts) != 0) {
        d["energy_normal"] = array_of(normal);
        d["energy_tangential"] = array_of(tangential);
        d["energy_rolling"] = array_of(rolling);
    }
    if ((set & ec::impact_speed) != 0) {
        d["impact_speed"] = array_of(speed);
    }
    if ((set & ec::kind) != 0) {
        d["kind"] = array_of(kind);
    }
    if (ids) {
        d["ids"] = array_of(id, {n, 2});
    }
    return d;
}

py::dict CoreRun::frames(const Strings& windows, bool velocities) const {
    const auto frames = analyzer::frames_of_windows(m_src, windows);
    const auto& meta = m_src.meta();
    const auto n = static_cast<py::ssize_t>(meta.particles.size());
    const auto f = static_cast<py::ssize_t>(frames.size());
    py::array_t<double> time(f);
    py::array_t<float> position({f, n, py::ssize_t{3}});
    py::array_t<float> velocity(velocities ? std::vector<py::ssize_t>{f, n, 3}
                                           : std::vector<py::ssize_t>{0, n, 3});
    double* time_out = time.mutable_data();
    float* position_out = position.mutable_data();
    float* velocity_out = velocity.mutable_data();
    {
        py::gil_scoped_release release;
        for (std::size_t k = 0; k < frames.size(); ++k) {
            const auto fr = m_src.reader().read_frame(frames[k]);
            fr.validate(meta.particles.size());
            time_out[k] = fr.time;
            std::copy(fr.position.begin(), fr.position.end(),
                      position_out + k * fr.position.size());
            if (velocities) {
                std::copy(fr.velocity.begin(), fr.velocity.end(),
                          velocity_out + k * fr.velocity.size());
            }
        }
    }
    py::dict d;
    d["time"] = time;
    d["position"] = position;
    if (velocities) {
        d["velocity"] = velocity;
    }
    d["species"] = array_of(meta.particles.species);
    d["radius"] = array_of(meta.particles.radius);
    return d;
}

} // namespace drumbeat::python
