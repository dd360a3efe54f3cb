#include "drumbeat/sim/simulation.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/scene_figures.hpp"
#include "drumbeat/schema/version.hpp"
#include "drumbeat/sim/thread_range.hpp"
#include "hot_clones.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numbers>
#include <omp.h>
#include <optional>

namespace drumbeat::sim {

namespace {

Vec3 to_vec(const schema::Vec3d& a) {
    return {a[0], a[1], a[2]};
}

ElasticBody species_body(const schema::Scene& scene, std::size_t s) {
    const auto& sp = scene.species[s];
    const auto& mat = scene.materials.at(static_cast<std::size_t>(sp.material));
    const double r = 0.5 * sp.diameter;
    return {scene.used_shear_modulus(sp.material), mat.poisson, r,
            mat.density * 4.0 / 3.0 * std::numbers::pi * r * r * r};
}

double default_skin(const schema::Scene& scene, double requested) {
    if (requested > 0.0) {
        return requested;
    }
    double r_min = std::numeric_limits<double>::infinity();
    for (const auto& s : scene.species) {
        r_min = std::min(r_min, 0.5 * s.diameter);
    }
    return std::isfinite(r_min) ? 0.3 * r_min : 1e-3;
}

} // namespace

Simulation::Simulation(const schema::Scene& scene, SimulationOptions options)
    : m_scene(scene), m_options(options),
      m_model(scene.contact.rolling, scene.contact.clamp_tension),
      m_walls(scene.drum.diameter, scene.drum.length), m_pair_table(scene.species_names()),
      m_gravity(to_vec(scene.gravity)), m_omega(scene.drum_omega()),
      m_omega_target(scene.drum_omega()), m_neighbours(default_skin(scene, options.skin)),
      m_events(options.event_batch_size, scene.output.event_ids) {
    const std::size_t ns = scene.species.size();
    if (ns == 0) {
        throw ConfigError("/species", "a scene needs at least one species");
    }
    m_props.resize(m_pair_table.size());
    m_pair_of.resize(ns * ns);
    m_wall_of.resize(ns);
    const auto& drum_mat = scene.materials.at(static_cast<std::size_t>(scene.drum.material));
    const double g_wall = scene.used_shear_modulus(scene.drum.material);
    for (std::size_t a = 0; a < ns; ++a) {
        const int ia = static_cast<int>(a);
        for (std::size_t b = a; b < ns; ++b) {
            const int ib = static_cast<int>(b);
            const auto& it = scene.interaction(ia, ib);
            const auto k = m_pair_table.index(ia, ib);
            m_props[k] =
                PairProperties::particles(species_body(scene, a), species_body(scene, b),
                                          it.restitution, it.static_friction, it.rolling_friction);
            m_pair_of[a * ns + b] = m_pair_of[b * ns + a] = k;
        }
        const auto& iw = scene.interaction(ia, schema::kWallSpecies);
        const auto kw = m_pair_table.index(ia, schema::kWallSpecies);
        m_props[kw] =
            PairProperties::particle_wall(species_body(scene, a), g_wall, drum_mat.poisson,
                                          iw.restitution, iw.static_friction, iw.rolling_friction);
        m_wall_of[a] = kw;
    }

    // One source of truth for the time step and the steps-per-contact check: SceneFigures, the
    // same numbers `drumbeat-sim --check` prints.
    const schema::SceneFigures figures(scene, m_options.impact_speed > 0.0
                                                  ? std::optional<double>(m_options.impact_speed)
                                                  : std::nullopt);
    m_dt = figures.time_step();
    if (!(m_dt > 0.0) || !std::isfinite(m_dt)) {
        throw ConfigError("/time", fmt::format("time step {} s is not positive", m_dt));
    }
    m_v_ref = figures.impact_speed();
    m_steps_per_contact = figures.worst_pair().steps_per_contact;
    m_warnings = figures.warnings();
    set_threads(m_options.threads == 0 ? omp_get_max_threads() : m_options.threads);
}

void Simulation::set_threads(int threads) {
    if (threads < 1) {
        throw ConfigError("threads", fmt::format("thread count {} is not at least 1", threads));
    }
    m_threads = threads;
    m_neighbours.set_threads(threads);
    m_accounts.assign(static_cast<std::size_t>(threads), ForceAccount{});
    m_shares.assign(static_cast<std::size_t>(threads), 1.0 / threads);
    m_equal_shares = true;
    if (m_pair_split.empty()) { // first call, from the constructor
        m_pair_split.assign(static_cast<std::size_t>(threads) + 1, 0);
    }
    repack_contacts(); // the split and the tables follow the thread count
}

void Simulation::set_thread_shares(std::span<const double> shares) {
    if (shares.size() != static_cast<std::size_t>(m_threads)) {
        throw ConfigError("threads",
                          fmt::format("{} thread shares for {} threads", shares.size(), m_threads));
    }
    double sum = 0;
    for (const double share : shares) {
        if (!(share > 0.0) || !std::isfinite(share)) {
            throw ConfigError("threads", fmt::format("thread share {} is not positive", share));
        }
        sum += share;
    }
    for (std::size_t t = 0; t < shares.size(); ++t) {
        m_shares[t] = shares[t] / sum;
    }
    m_equal_shares = false;
    repack_contacts();
}

std::pair<std::size_t, std::size_t> Simulation::particle_range(int t) const noexcept {
    const std::size_t n = m_x.size();
    if (m_particle_split.size() != static_cast<std::size_t>(m_threads) + 1 ||
        m_particle_split.back() != n) {
        return thread_range(n, t, m_threads);
    }
    return {m_particle_split[static_cast<std::size_t>(t)],
            m_particle_split[static_cast<std::size_t>(t) + 1]};
}

void Simulation::rebalance() {
    std::vector<double> busy(m_accounts.size());
    for (std::size_t t = 0; t < m_accounts.size(); ++t) {
        busy[t] = m_accounts[t].busy;
        m_accounts[t].busy = 0;
    }
    m_shares = rebalanced_shares(m_shares, busy);
    m_equal_shares = false;
}

std::uint32_t Simulation::add_particle(int species, const Vec3& x, const Vec3& v,
                                       const Vec3& omega) {
    if (species < 0 || species >= static_cast<int>(m_scene.species.size())) {
        throw ConfigError("/particles", fmt::format("species index {} does not exist", species));
    }
    const auto body = species_body(m_scene, static_cast<std::size_t>(species));
    const auto index = static_cast<std::uint32_t>(m_x.size());
    m_x.push_back(x);
    m_v.push_back(v);
    m_w.push_back(omega);
    m_f.emplace_back(Vec3::Zero());
    m_t.emplace_back(Vec3::Zero());
    m_radius.push_back(body.radius);
    m_mass.push_back(body.mass);
    m_inv_mass.push_back(1.0 / body.mass);
    m_inv_inertia.push_back(1.0 / (0.4 * body.mass * body.radius * body.radius));
    m_species.push_back(static_cast<std::uint8_t>(species));
    m_id.push_back(index);
    m_wall_contacts.emplace_back();
    m_wall_active.push_back(0);
    m_forces_ready = false;
    return index;
}

void Simulation::add_scene_particles() {
    for (const auto& p : m_scene.particles) {
        add_particle(p.species, to_vec(p.position), to_vec(p.velocity), to_vec(p.angular_velocity));
    }
}

double Simulation::spun_up_omega() const noexcept {
    const double spin_up = m_scene.drum.spin_up;
    if (!(spin_up > 0.0)) {
        return m_omega_target;
    }
    return m_omega_target * std::clamp((m_time - m_time_origin) / spin_up, 0.0, 1.0);
}

void Simulation::set_drum_omega(double omega) {
    m_omega_target = omega;
    m_omega = spun_up_omega();
    update_energy_reference();
}

void Simulation::update_energy_reference() {
    double mass = 0;
    double kinetic = 0;
    for (std::size_t i = 0; i < m_x.size(); ++i) {
        mass += m_mass[i];
        kinetic +=
            0.5 * m_mass[i] * m_v[i].squaredNorm() + 0.5 / m_inv_inertia[i] * m_w[i].squaredNorm();
    }
    const double d = m_scene.drum.diameter;
    const double shell = 0.5 * std::abs(m_omega_target) * d;
    const double reference = mass * (m_gravity.norm() * d + 0.5 * shell * shell) + kinetic;
    m_energy_limit = m_options.kinetic_energy_factor * std::max(reference, 1e-300);
}

void Simulation::prepare_forces() {
    if (!m_forces_ready) {
        update_energy_reference();
        reset_forces();
        compute_forces(0.0, m_neighbours.needs_rebuild(m_x));
        m_forces_ready = true;
    }
}

void Simulation::step() {
    prepare_forces();
    const std::size_t n = m_x.size();
    const int threads = m_threads;
    // First half kick and drift; the forces, used for the last time, restart from gravity, and
    // the displacement since the neighbour build is checked (NeighbourList::needs_rebuild, one
    // pass instead of three). Before a first build the list is stale anyway.
    const bool built = m_neighbours.built_for(n);
    const Vec3* x_build = built ? m_neighbours.build_positions().data() : m_x.data();
    const double limit2 = m_neighbours.displacement_limit2();
    bool stale = !built;
    const bool timed = m_options.balance_by_time && threads > 1;
#pragma omp parallel num_threads(threads) if (threads > 1) reduction(|| : stale)
    {
        const int thread = threads > 1 ? omp_get_thread_num() : 0;
        const auto [begin, end] = particle_range(thread);
        const double start = timed ? omp_get_wtime() : 0.0;
        stale = stale | kick_drift(begin, end, x_build, limit2);
        if (timed) {
            m_accounts[static_cast<std::size_t>(thread)].busy += omp_get_wtime() - start;
        }
    }
    ++m_steps;
    ++m_steps_since_origin;
    m_time = m_time_origin + static_cast<double>(m_steps_since_origin) * m_dt;
    m_omega = spun_up_omega();
    // The second half kick runs inside the force region (compute_forces, finish): each thread
    // sums the kinetic energy of its range and flags a bad state for check_state() to name.
    // Partial sums are added in thread order (reproducible for a fixed thread count). One test
    // per particle suffices: a non-finite position fails the drum's bounds (every comparison
    // with NaN is false), and a non-finite v or ω makes the kinetic sum non-finite, which fails
    // the energy bound below.
    const bool bad = compute_forces(m_dt, stale, true);
    double kinetic = 0;
    for (const ForceAccount& a : m_accounts) {
        kinetic += a.kinetic;
    }
    if (bad || !(0.5 * kinetic <= m_energy_limit)) {
        check_state(0.5 * kinetic);
    }
}

// Local pointers in both passes: through the members the compiler reloads every array's data
// pointer after each store (Eigen's SSE stores may alias anything), ~40 % more instructions.
DRUMBEAT_HOT_CLONES
bool Simulation::kick_drift(std::size_t begin, std::size_t end, const Vec3* x_build,
                            double limit2) noexcept {
    const double dt = m_dt;
    const double h = 0.5 * dt;
    Vec3* const x = m_x.data();
    Vec3* const v = m_v.data();
    Vec3* const w = m_w.data();
    Vec3* const f = m_f.data();
    Vec3* const t = m_t.data();
    const double* const mass = m_mass.data();
    const double* const inv_mass = m_inv_mass.data();
    const double* const inv_inertia = m_inv_inertia.data();
    const Vec3 gravity = m_gravity;
    const Vec3 zero = Vec3::Zero();
    bool stale = false;
    for (std::size_t i = begin; i < end; ++i) {
        v[i] += (h * inv_mass[i]) * f[i];
        w[i] += (h * inv_inertia[i]) * t[i];
        x[i] += dt * v[i];
        f[i] = mass[i] * gravity;
        t[i] = zero;
        stale = stale | ((x[i] - x_build[i]).squaredNorm() > limit2);
    }
    return stale;
}

DRUMBEAT_HOT_CLONES
bool Simulation::second_kick(std::size_t begin, std::size_t end, double& kinetic) noexcept {
    const double h = 0.5 * m_dt;
    const Vec3* const x = m_x.data();
    Vec3* const v = m_v.data();
    Vec3* const w = m_w.data();
    const Vec3* const f = m_f.data();
    const Vec3* const t = m_t.data();
    const double* const mass = m_mass.data();
    const double* const inv_mass = m_inv_mass.data();
    const double* const inv_inertia = m_inv_inertia.data();
    const double* const radius = m_radius.data();
    const DrumWalls walls = m_walls;
    double sum = 0;
    bool bad = false;
    for (std::size_t i = begin; i < end; ++i) {
        v[i] += (h * inv_mass[i]) * f[i];
        w[i] += (h * inv_inertia[i]) * t[i];
        // I = (2/5) m r² (add_particle), without the division of 1 / m_inv_inertia.
        const double r2 = radius[i] * radius[i];
        sum += mass[i] * (v[i].squaredNorm() + 0.4 * r2 * w[i].squaredNorm());
        bad = bad | !walls.contains(x[i]);
    }
    kinetic = sum;
    return bad;
}

void Simulation::run(double duration, const std::function<void(const RunProgress&)>& progress) {
    const auto n = static_cast<std::uint64_t>(std::llround(std::max(duration, 0.0) / m_dt));
    const double end_time = m_time + static_cast<double>(n) * m_dt;
    if (m_frames_written == 0) {
        prepare_forces();
        write_output();
    }
    const double interval = m_scene.output.frame_interval;
    for (std::uint64_t s = 0; s < n && !stop_requested(); ++s) {
        step();
        const double next_frame = m_time_origin + static_cast<double>(m_frames_written) * interval;
        if (interval > 0.0 && m_time >= next_frame - 0.5 * m_dt) {
            write_output();
            if (progress) {
                progress({m_time, end_time, m_steps, m_events.count()});
            }
        }
    }
    m_events.flush();
    if (progress) {
        progress({m_time, end_time, m_steps, m_events.count()});
    }
}

double Simulation::settle(double max_time, double speed_threshold) {
    const double omega = m_omega;
    auto* sink = m_events.sink();
    m_events.set_sink(nullptr);
    set_drum_omega(0.0);
    const double start = m_time;
    // every millisecond of settling, clamped so that the cast is defined (and never 0) for any dt
    const auto check_every = static_cast<std::uint64_t>(std::clamp(1e-3 / m_dt, 1.0, 1e12));
    while (m_time - start < max_time && !stop_requested()) {
        step();
        if (m_steps % check_every == 0 && m_time - start > 0.05) {
            double speed = 0;
            for (const auto& v : m_v) {
                speed += v.norm();
            }
            if (speed <= speed_threshold * static_cast<double>(std::max<std::size_t>(size(), 1))) {
                break;
            }
        }
    }
    const double settled = m_time - start;
    // Reset the clock and the account: the run starts at t = 0 from the settled state.
    m_time = m_time_origin = 0;
    m_steps_since_origin = 0;
    m_dissipated = {};
    m_drive_work = m_residual = 0;
    for (auto& table : m_contact_tables) {
        for (auto& c : table.records) {
            c.episode.begin(0.0, 0.0);
        }
    }
    for (auto& w : m_wall_contacts) {
        for (auto& c : w) {
            c.episode.begin(0.0, 0.0);
        }
    }
    m_events = EventCollector(m_options.event_batch_size, m_scene.output.event_ids);
    m_events.set_sink(sink);
    set_drum_omega(omega);
    m_forces_ready = false; // re-sample the forces with the drum speed of the run
    return settled;
}

void Simulation::write_output() {
    auto* sink = m_events.sink();
    ++m_frames_written;
    if (sink == nullptr) {
        return;
    }
    m_events.flush();
    sink->write_frame(frame());
    sink->write_ledger(ledger());
}

schema::LedgerRecord Simulation::ledger() const {
    schema::LedgerRecord r{};
    r.time = m_time;
    for (std::size_t i = 0; i < m_x.size(); ++i) {
        r.kinetic += 0.5 * m_mass[i] * m_v[i].squaredNorm();
        r.rotational += 0.5 / m_inv_inertia[i] * m_w[i].squaredNorm();
        r.gravitational -= m_mass[i] * m_gravity.dot(m_x[i]);
    }
    r.elastic = m_elastic;
    r.drive_work = m_drive_work;
    r.dissipated_normal = m_dissipated.normal;
    r.dissipated_tangential = m_dissipated.tangential;
    r.dissipated_rolling = m_dissipated.rolling;
    r.drum_torque = m_drum_torque;
    return r;
}

schema::Frame Simulation::frame() const {
    schema::Frame f;
    f.time = m_time;
    f.position.resize(3 * m_x.size());
    f.velocity.resize(3 * m_x.size());
    for (std::size_t i = 0; i < m_x.size(); ++i) {
        const std::size_t at = 3 * static_cast<std::size_t>(m_id[i]); // frames are in id order
        for (int k = 0; k < 3; ++k) {
            f.position[at + static_cast<std::size_t>(k)] = static_cast<float>(m_x[i][k]);
            f.velocity[at + static_cast<std::size_t>(k)] = static_cast<float>(m_v[i][k]);
        }
    }
    return f;
}

schema::RunMeta Simulation::run_meta() const {
    schema::RunMeta m;
    m.schema_version = schema::kSchemaVersion;
    m.software_version = schema::kSoftwareVersion;
    m.seed = m_scene.seed;
    m.scene_json = m_scene.source.is_null() ? std::string{} : m_scene.source.dump();
    m.scene_source = m_scene.source_text;
    m.drum_diameter = m_scene.drum.diameter;
    m.drum_length = m_scene.drum.length;
    m.drum_speed = m_omega_target;
    m.frame_interval = m_scene.output.frame_interval;
    m.segment_interval = m_scene.output.segment_interval;
    for (const auto& s : m_scene.species) {
        const auto& mat = m_scene.materials.at(static_cast<std::size_t>(s.material));
        m.species.push_back({s.name, s.role, mat.name, s.diameter, mat.density});
    }
    m.pairs = m_pair_table;
    // The particle table in id order (the order of the frames).
    m.particles.species.resize(m_species.size());
    m.particles.radius.resize(m_radius.size());
    for (std::size_t i = 0; i < m_id.size(); ++i) {
        m.particles.species[m_id[i]] = m_species[i];
        m.particles.radius[m_id[i]] = static_cast<float>(m_radius[i]);
    }
    return m;
}

double Simulation::open_contact_energy() const {
    double e = 0;
    for (const auto& table : m_contact_tables) { // released slots are inactive
        for (const auto& c : table.records) {
            e += c.history.active ? c.episode.energy() : 0.0;
        }
    }
    for (const auto& w : m_wall_contacts) {
        for (const auto& c : w) {
            e += c.history.active ? c.episode.energy() : 0.0;
        }
    }
    return e;
}

std::size_t Simulation::open_contacts() const {
    std::size_t n = 0;
    for (const auto& table : m_contact_tables) {
        for (const auto& c : table.records) {
            n += c.history.active ? 1 : 0;
        }
    }
    for (const auto& w : m_wall_contacts) {
        for (const auto& c : w) {
            n += c.history.active ? 1 : 0;
        }
    }
    return n;
}

} // namespace drumbeat::sim
