#include "drumbeat/analyzer/rrte.hpp"

#include "drumbeat/schema/error.hpp"

#include <cmath>
#include <fmt/format.h>
#include <limits>

namespace drumbeat::analyzer {

std::string to_string(Normalize n) {
    switch (n) {
    case Normalize::region:
        return "region";
    case Normalize::run:
        return "run";
    case Normalize::none:
        return "none";
    }
    return "?";
}

std::string to_string(TimeNorm t) {
    return t == TimeNorm::duration ? "duration" : "frames";
}

Normalize parse_normalize(const std::string& text, const std::string& option) {
    if (text == "region") {
        return Normalize::region;
    }
    if (text == "run") {
        return Normalize::run;
    }
    if (text == "none") {
        return Normalize::none;
    }
    throw ConfigError(option,
                      fmt::format("unknown normalisation '{}'; allowed: region, run, none", text));
}

TimeNorm parse_time_norm(const std::string& text, const std::string& option) {
    if (text == "duration") {
        return TimeNorm::duration;
    }
    if (text == "frames") {
        return TimeNorm::frames;
    }
    throw ConfigError(
        option, fmt::format("unknown time normalisation '{}'; allowed: duration, frames", text));
}

namespace {

std::optional<double> time_divisor(const TimeWindow& window, std::uint64_t frames, TimeNorm norm) {
    const double t = norm == TimeNorm::duration ? window.duration() : static_cast<double>(frames);
    return t > 0.0 ? std::optional<double>(t) : std::nullopt;
}

/// value / (n_obj · T) with the region/run/none choice; nullopt when undefined.
std::optional<double> normalised(double energy, double occupancy_sum, const RrteResult& r) {
    if (!r.time_divisor) {
        return std::nullopt;
    }
    double n_obj = 1.0;
    if (r.normalize == Normalize::region) {
        if (r.frames == 0) {
            return std::nullopt;
        }
        n_obj = occupancy_sum / static_cast<double>(r.frames);
        if (!(n_obj >= r.min_particles)) {
            return std::nullopt;
        }
    } else if (r.normalize == Normalize::run) {
        if (r.run_particles == 0) {
            return std::nullopt;
        }
        n_obj = static_cast<double>(r.run_particles);
    }
    return energy / (n_obj * *r.time_divisor);
}

} // namespace

RrteResult compute_rrte(const RegionTotals& totals, const Grid& grid,
                        const std::vector<std::string>& pair_names, std::size_t run_particles,
                        const RrteOptions& options) {
    if (!(options.min_particles > 0.0) || !std::isfinite(options.min_particles)) {
        throw ConfigError("--min-particles",
                          fmt::format("threshold {} particles; allowed: a finite number > 0",
                                      options.min_particles));
    }
    const auto cells = static_cast<std::size_t>(grid.cell_count());
    if (totals.energy.size() != cells || totals.occupancy.size() != cells) {
        throw InternalError(fmt::format("RRTE of grid {} ({} cells) given totals of {} cells",
                                        grid.spec().label(), cells, totals.energy.size()));
    }
    RrteResult r;
    r.grid = grid.spec();
    r.n = grid.n_i();
    r.n_j = grid.n_j();
    r.axial = grid.n_z();
    r.window = totals.window;
    r.pairs = pair_names;
    r.events = totals.selected_events;
    r.energy = totals.selected_energy;
    r.normalize = options.normalize;
    r.time_norm = options.time_norm;
    r.min_particles = options.min_particles;
    r.frames = totals.frames;
    r.time_divisor = time_divisor(totals.window, totals.frames, options.time_norm);
    r.run_particles = run_particles;
    r.outside_events = totals.outside_events;
    r.outside_energy = totals.outside_energy;
    if (r.time_divisor && run_particles > 0) {
        r.total_rrte = r.energy / (static_cast<double>(run_particles) * *r.time_divisor);
    }

    const int ni = grid.n_i();
    const int nj = grid.n_j();
    const int nz = grid.n_z();
    // Sums over z (radial) and over j (axial), energy and occupancy.
    std::vector<double> e_ij(static_cast<std::size_t>(ni * nj), 0.0);
    std::vector<double> o_ij(e_ij.size(), 0.0);
    std::vector<double> e_iz(static_cast<std::size_t>(ni * nz), 0.0);
    std::vector<double> o_iz(e_iz.size(), 0.0);
    for (int i = 0; i < ni; ++i) {
        for (int j = 0; j < nj; ++j) {
            for (int k = 0; k < nz; ++k) {
                const auto c = static_cast<std::size_t>(grid.index(i, j, k));
                const double occ = static_cast<double>(totals.occupancy[c]);
                e_ij[static_cast<std::size_t>(i * nj + j)] += totals.energy[c];
                o_ij[static_cast<std::size_t>(i * nj + j)] += occ;
                e_iz[static_cast<std::size_t>(i * nz + k)] += totals.energy[c];
                o_iz[static_cast<std::size_t>(i * nz + k)] += occ;
            }
        }
    }
    r.radial.assign(static_cast<std::size_t>(ni), {});
    r.axial_map.assign(static_cast<std::size_t>(ni), {});
    for (int i = 0; i < ni; ++i) {
        auto& row = r.radial[static_cast<std::size_t>(i)];
        for (int j = 0; j < nj; ++j) {
            const auto m = static_cast<std::size_t>(i * nj + j);
            row.push_back(normalised(e_ij[m], o_ij[m], r));
        }
        auto& arow = r.axial_map[static_cast<std::size_t>(i)];
        for (int k = 0; k < nz; ++k) {
            const auto m = static_cast<std::size_t>(i * nz + k);
            arow.push_back(normalised(e_iz[m], o_iz[m], r));
        }
    }
    return r;
}

RrteField compute_rrte_field(const RegionTotals& totals, const RrteResult& result) {
    const std::size_t cells = totals.energy.size();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    RrteField f;
    f.energy = totals.energy;
    f.events = totals.events;
    f.particles.resize(cells, nan);
    f.rrte.resize(cells, nan);
    for (std::size_t c = 0; c < cells; ++c) {
        const auto occupancy = static_cast<double>(totals.occupancy[c]);
        if (totals.frames > 0) {
            f.particles[c] = occupancy / static_cast<double>(totals.frames);
        }
        f.rrte[c] = normalised(totals.energy[c], occupancy, result).value_or(nan);
    }
    return f;
}

namespace {

nlohmann::json rows_json(const MapRows& rows) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& row : rows) {
        nlohmann::json jr = nlohmann::json::array();
        for (const auto& v : row) {
            jr.push_back(v ? nlohmann::json(*v) : nlohmann::json(nullptr));
        }
        out.push_back(std::move(jr));
    }
    return out;
}

nlohmann::json optional_json(const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

} // namespace

nlohmann::json to_json(const RrteResult& r) {
    nlohmann::json grid = {{"n", r.n}, {"axial", r.axial}};
    grid["kind"] = r.grid.kind == GridKind::cartesian ? "cartesian" : "cylindrical";
    if (r.grid.kind == GridKind::cylindrical) {
        grid["n_theta"] = r.n_j;
    }
    return {{"grid", grid},
            {"window", {r.window.t0, r.window.t1}},
            {"pairs", r.pairs},
            {"events", r.events},
            {"energy", r.energy},
            {"total_rrte", optional_json(r.total_rrte)},
            {"radial", rows_json(r.radial)},
            {"axial", rows_json(r.axial_map)},
            {"normalize", to_string(r.normalize)},
            {"time_norm", to_string(r.time_norm)},
            {"min_particles", r.min_particles},
            {"frames", r.frames},
            {"time_divisor", optional_json(r.time_divisor)},
            {"particles", r.run_particles},
            {"outside", {{"events", r.outside_events}, {"energy", r.outside_energy}}}};
}

std::vector<TotalRrtePoint> total_rrte_series(const RegionAccumulator& accumulator,
                                              std::size_t grid, TimeNorm time_norm) {
    std::vector<TotalRrtePoint> out;
    const std::size_t n_run = accumulator.particles().counted_total();
    for (std::size_t w = 0; w < accumulator.windows().size(); ++w) {
        const RegionTotals t = accumulator.totals(grid, w);
        TotalRrtePoint p;
        p.window = t.window;
        p.events = t.selected_events;
        p.energy = t.selected_energy;
        const auto divisor = time_divisor(t.window, t.frames, time_norm);
        if (divisor && n_run > 0) {
            p.total_rrte = p.energy / (static_cast<double>(n_run) * *divisor);
        }
        out.push_back(p);
    }
    return out;
}

nlohmann::json to_json(const std::vector<TotalRrtePoint>& series) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& p : series) {
        out.push_back({{"window", {p.window.t0, p.window.t1}},
                       {"t", 0.5 * (p.window.t0 + p.window.t1)},
                       {"events", p.events},
                       {"energy", p.energy},
                       {"total_rrte", optional_json(p.total_rrte)}});
    }
    return out;
}

} // namespace drumbeat::analyzer
