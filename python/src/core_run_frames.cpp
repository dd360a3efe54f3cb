/// CoreRun's frame analyses (si, lacey, repose), the spectrum and the time series.
#include "convert.hpp"
#include "core_run.hpp"
#include "drumbeat/analyzer/acnn_index.hpp"
#include "drumbeat/analyzer/analysis_request.hpp"
#include "drumbeat/analyzer/energy_spectrum.hpp"
#include "drumbeat/analyzer/file_analyses.hpp"
#include "drumbeat/analyzer/lacey_index.hpp"
#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/analyzer/particle_groups.hpp"
#include "drumbeat/analyzer/repose_angle.hpp"
#include "drumbeat/schema/error.hpp"

#include <fmt/format.h>
#include <map>

namespace drumbeat::python {

namespace {

/// The ACNN options of `si` and `timeseries`, validated with the CLI's messages.
analyzer::AcnnOptions acnn_options(const std::string& grid, const std::string& method,
                                   std::optional<int> slabs, int repeats, std::uint64_t seed) {
    analyzer::AcnnOptions o;
    if (method == "r1") {
        o.method = analyzer::AcnnMethod::r1;
    } else if (method == "r2") {
        o.method = analyzer::AcnnMethod::r2;
    } else {
        throw ConfigError("--method", fmt::format("unknown method '{}'; allowed: r1, r2", method));
    }
    o.grid = analyzer::parse_grid(grid, false);
    if (slabs) {
        if (*slabs < 1) {
            throw ConfigError("--slabs",
                              fmt::format("bad value {}; allowed: an integer >= 1", *slabs));
        }
        o.grid.axial = *slabs;
    }
    o.repeats = repeats;
    o.seed = seed;
    return o;
}

} // namespace

py::dict CoreRun::si(const std::string& grid, const std::string& method, std::optional<int> slabs,
                     int repeats, std::uint64_t seed, const Strings& windows) const {
    const analyzer::AcnnIndex acnn(m_src.meta(), acnn_options(grid, method, slabs, repeats, seed));
    const auto frames = analyzer::frames_of_windows(m_src, windows);
    std::vector<analyzer::AcnnResult> results;
    {
        py::gil_scoped_release release;
        for (const auto k : frames) {
            results.push_back(acnn.evaluate(m_src.reader().read_frame(k)));
        }
    }
    const auto nz = static_cast<std::size_t>(acnn.grid().n_z());
    std::vector<double> time;
    std::vector<double> si;
    std::vector<double> l_now;
    std::vector<double> l_seg;
    std::vector<double> l_mix;
    std::vector<double> phi;
    for (const auto& r : results) {
        time.push_back(r.time);
        si.push_back(or_nan(r.si));
        l_now.push_back(r.l_now);
        l_seg.push_back(r.l_seg);
        l_mix.push_back(r.l_mix);
        for (std::size_t z = 0; z < nz; ++z) {
            phi.push_back(z < r.media_fraction.size() ? or_nan(r.media_fraction[z])
                                                      : std::numeric_limits<double>::quiet_NaN());
        }
    }
    py::dict d;
    d["time"] = array_of(time);
    d["si"] = array_of(si);
    d["l_now"] = array_of(l_now);
    d["l_seg"] = array_of(l_seg);
    d["l_mix"] = array_of(l_mix);
    d["media_fraction"] =
        array_of(phi, {static_cast<py::ssize_t>(results.size()), static_cast<py::ssize_t>(nz)});
    d["slabs"] = acnn.grid().n_z();
    return d;
}

py::dict CoreRun::lacey(const std::string& grid, bool cylindrical, int n_min,
                        const Strings& windows) const {
    if (n_min < 1) {
        throw ConfigError("--min-particles",
                          fmt::format("bad value {}; allowed: an integer >= 1", n_min));
    }
    analyzer::LaceyOptions o;
    o.grid = analyzer::parse_grid(grid, cylindrical);
    o.n_min = static_cast<std::size_t>(n_min);
    const analyzer::LaceyIndex lacey(m_src.meta(), o);
    const auto frames = analyzer::frames_of_windows(m_src, windows);
    std::vector<analyzer::LaceyResult> results;
    {
        py::gil_scoped_release release;
        for (const auto k : frames) {
            results.push_back(lacey.evaluate(m_src.reader().read_frame(k)));
        }
    }
    const auto nz = static_cast<std::size_t>(lacey.grid().n_z());
    std::vector<double> time;
    std::vector<double> drum;
    std::vector<double> sections;
    for (const auto& r : results) {
        time.push_back(r.time);
        drum.push_back(or_nan(r.drum.index));
        for (std::size_t z = 0; z < nz; ++z) {
            sections.push_back(z < r.sections.size() ? or_nan(r.sections[z].index)
                                                     : std::numeric_limits<double>::quiet_NaN());
        }
    }
    py::dict d;
    d["time"] = array_of(time);
    d["drum"] = array_of(drum);
    d["sections"] = array_of(
        sections, {static_cast<py::ssize_t>(results.size()), static_cast<py::ssize_t>(nz)});
    return d;
}

py::dict CoreRun::repose(const Strings& windows, double z_lo, double z_hi, double column_width,
                         double wall_margin) const {
    const auto& meta = m_src.meta();
    analyzer::ReposeOptions o;
    o.z_lo_fraction = z_lo;
    o.z_hi_fraction = z_hi;
    o.column_width = column_width;
    o.wall_margin = wall_margin;
    const analyzer::ParticleGroups groups(meta);
    const analyzer::ReposeAngleEstimator estimator(meta.drum_diameter, meta.drum_length, groups, o);
    const auto frames = analyzer::frames_of_windows(m_src, windows);
    std::vector<double> time;
    std::vector<std::uint64_t> particles;
    std::vector<double> centroid;
    std::vector<double> surface;
    std::vector<std::uint64_t> columns;
    {
        py::gil_scoped_release release;
        for (const auto k : frames) {
            const auto r = estimator.measure(m_src.reader().read_frame(k));
            time.push_back(r.time);
            particles.push_back(r.particles);
            centroid.push_back(or_nan(r.centroid));
            surface.push_back(or_nan(r.surface));
            columns.push_back(r.surface_columns);
        }
    }
    py::dict d;
    d["time"] = array_of(time);
    d["particles"] = array_of(particles);
    d["centroid"] = array_of(centroid);
    d["surface"] = array_of(surface);
    d["surface_columns"] = array_of(columns);
    return d;
}

py::list CoreRun::spectrum(const Strings& windows, const std::string& pairs, int bins, double e_min,
                           double e_max) const {
    const auto& meta = m_src.meta();
    analyzer::AnalysisOptions opts;
    opts.windows = windows;
    opts.pairs = pairs;
    const auto req = analyzer::resolve(opts, meta, m_src.span(), m_src.path().string(),
                                       {analyzer::OutputFormat::json});
    const analyzer::LogBins log_bins(e_min, e_max, bins);
    const analyzer::PairSelection selection(meta.pairs, req.pair_list);
    std::vector<analyzer::EnergySpectrum> spectra;
    for (const auto& w : req.windows) {
        spectra.emplace_back(meta.pairs, selection, log_bins, w);
    }
    {
        py::gil_scoped_release release;
        m_src.for_each_event_batch(req.windows, [&](const schema::EventBatch& b) {
            for (auto& s : spectra) {
                s.add(b);
            }
        });
    }
    std::vector<double> edge;
    for (int b = 0; b <= log_bins.bins(); ++b) {
        edge.push_back(log_bins.edge(b));
    }
    py::list out;
    for (std::size_t w = 0; w < spectra.size(); ++w) {
        py::dict d;
        d["window"] = py::make_tuple(req.windows[w].t0, req.windows[w].t1);
        d["edges"] = array_of(edge);
        py::dict counts;
        py::dict energy;
        py::dict under;
        py::dict over;
        for (const auto& h : spectra[w].histograms()) {
            counts[py::str(h.pair)] = array_of(h.counts);
            energy[py::str(h.pair)] = array_of(h.energy);
            under[py::str(h.pair)] = py::make_tuple(h.underflow, h.underflow_energy);
            over[py::str(h.pair)] = py::make_tuple(h.overflow, h.overflow_energy);
        }
        d["counts"] = counts;
        d["energy"] = energy;
        d["underflow"] = under;
        d["overflow"] = over;
        d["json"] = to_py(analyzer::to_json(spectra[w]));
        out.append(d);
    }
    return out;
}

py::dict CoreRun::timeseries(double width, double step, const std::string& pairs,
                             const std::string& time_norm, const std::string& grid,
                             const std::string& method, std::optional<int> slabs, int repeats,
                             std::uint64_t seed) const {
    const auto& meta = m_src.meta();
    const auto span = m_src.span();
    const auto windows = analyzer::sliding_windows(span.t0, span.t1, width, step, 100'000);
    const std::string pair_list = pairs.empty() ? analyzer::default_pairs(meta) : pairs;
    const analyzer::PairSelection selection(meta.pairs, pair_list);
    const auto norm = analyzer::parse_time_norm(time_norm);
    const analyzer::AcnnIndex acnn(meta, acnn_options(grid, method, slabs, repeats, seed));
    analyzer::GridSpec whole;
    whole.n = 1;
    whole.axial = 1;
    analyzer::RegionAccumulator acc({analyzer::Grid(whole, meta.drum_diameter, meta.drum_length)},
                                    windows, selection, analyzer::ParticleGroups(meta));
    std::vector<analyzer::TotalRrtePoint> series;
    std::vector<double> si;
    std::vector<double> si_time;
    {
        py::gil_scoped_release release;
        m_src.for_each_event_batch(windows, [&](const schema::EventBatch& b) { acc.add(b); });
        series = analyzer::total_rrte_series(acc, 0, norm);
        // SI at the frame nearest each window's centre, as drumbeat-analyze timeseries.
        std::map<std::size_t, analyzer::AcnnResult> si_at;
        for (const auto& p : series) {
            const auto f =
                analyzer::nearest_frame(m_src.frame_times(), 0.5 * (p.window.t0 + p.window.t1));
            if (!f) {
                si.push_back(std::numeric_limits<double>::quiet_NaN());
                si_time.push_back(std::numeric_limits<double>::quiet_NaN());
                continue;
            }
            if (!si_at.contains(*f)) {
                si_at.emplace(*f, acnn.evaluate(m_src.reader().read_frame(*f)));
            }
            si.push_back(or_nan(si_at.at(*f).si));
            si_time.push_back(si_at.at(*f).time);
        }
    }
    std::vector<double> t0;
    std::vector<double> t1;
    std::vector<std::uint64_t> events;
    std::vector<double> energy;
    std::vector<double> total;
    for (const auto& p : series) {
        t0.push_back(p.window.t0);
        t1.push_back(p.window.t1);
        events.push_back(p.events);
        energy.push_back(p.energy);
        total.push_back(or_nan(p.total_rrte));
    }
    py::dict d;
    d["t0"] = array_of(t0);
    d["t1"] = array_of(t1);
    d["events"] = array_of(events);
    d["energy"] = array_of(energy);
    d["total_rrte"] = array_of(total);
    d["si"] = array_of(si);
    d["si_time"] = array_of(si_time);
    py::list names;
    for (const auto& n : selection.names()) {
        names.append(n);
    }
    d["pairs"] = names;
    return d;
}

} // namespace drumbeat::python
