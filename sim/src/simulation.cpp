#include "drumbeat/sim/simulation.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/scene_figures.hpp"
#include "drumbeat/schema/version.hpp"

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
      m_gravity(to_vec(scene.gravity)), m_neighbours(default_skin(scene, options.skin)),
      m_events(options.event_batch_size, scene.output.event_ids), m_omega(scene.drum_omega()),
      m_omega_target(scene.drum_omega()) {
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
    m_guard = StabilityGuard(m_options.overlap_limit, m_options.kinetic_energy_factor,
                             scene.time.step.has_value(), m_walls);
    // The default: OMP_NUM_THREADS or every core, within OMP_THREAD_LIMIT (omp_team.hpp).
    set_threads(m_options.threads == 0 ? std::min(omp_get_max_threads(), omp_get_thread_limit())
                                       : m_options.threads);
}

void Simulation::set_threads(int threads) {
    m_partition.set_threads(threads);
    m_neighbours.set_threads(threads);
    m_accounts.assign(static_cast<std::size_t>(threads), ForceAccount{});
    repack_contacts(); // the split and the tables follow the thread count
}

void Simulation::set_thread_shares(std::span<const double> shares) {
    m_partition.set_shares(shares);
    repack_contacts();
}

void Simulation::repack_contacts() {
    m_contacts.repack(m_partition, m_neighbours.pairs(), m_p.size());
}

std::uint32_t Simulation::add_particle(int species, const Vec3& x, const Vec3& v,
                                       const Vec3& omega) {
    catalogue_particle(species);
    const auto& body = m_catalogue.body(static_cast<std::uint32_t>(m_catalogue.size() - 1));
    const auto index =
        m_p.add(static_cast<std::uint8_t>(species), body.radius, body.mass, x, v, omega);
    m_contacts.add_particle();
    return index;
}

void Simulation::catalogue_particle(int species) {
    if (species < 0 || species >= static_cast<int>(m_scene.species.size())) {
        throw ConfigError("/particles", fmt::format("species index {} does not exist", species));
    }
    const auto body = species_body(m_scene, static_cast<std::size_t>(species));
    m_catalogue.add(static_cast<std::uint8_t>(species), body.radius, body.mass);
    m_forces_ready = false;
}

void Simulation::add_scene_particles() {
    for (const auto& p : m_scene.particles) {
        add_particle(p.species, to_vec(p.position), to_vec(p.velocity), to_vec(p.angular_velocity));
    }
}

// With a domain, the state gathered by id (gather_state): a rank's own arrays hold other ranks'
// particles stale (or not at all); without one, or on a rank the gather did not reach, the
// arrays.
schema::LedgerRecord Simulation::ledger() const {
    const GatheredState g = gathered_state();
    if (!g.x.empty()) {
        return m_ledger.record(g.x, g.v, g.w, m_catalogue, m_gravity, m_time); // in id order
    }
    return m_ledger.record(m_p, m_gravity, m_time);
}

schema::Frame Simulation::frame() const {
    schema::Frame f;
    f.time = m_time;
    const GatheredState g = gathered_state();
    if (m_domain != nullptr && g.x.empty()) {
        return f; // a rank the gather did not reach: its sink forwards rank 0's frame alone
    }
    const std::size_t n = m_catalogue.size(); // the run's particles, by id
    f.position.resize(3 * n);
    f.velocity.resize(3 * n);
    const auto put = [&](std::size_t id, const Vec3& x, const Vec3& v) {
        for (int k = 0; k < 3; ++k) {
            f.position[3 * id + static_cast<std::size_t>(k)] = static_cast<float>(x[k]);
            f.velocity[3 * id + static_cast<std::size_t>(k)] = static_cast<float>(v[k]);
        }
    };
    if (!g.x.empty()) {
        for (std::size_t id = 0; id < n; ++id) {
            put(id, g.x[id], g.v[id]);
        }
        return f;
    }
    for (std::size_t i = 0; i < m_p.x.size(); ++i) {
        put(m_p.id[i], m_p.x[i], m_p.v[i]); // frames are in id order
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
    // The particle table in id order (the order of the frames), from the catalogue (a
    // decomposed rank's arrays may not hold every particle).
    const std::size_t n = m_catalogue.size();
    m.particles.species.resize(n);
    m.particles.radius.resize(n);
    for (std::uint32_t id = 0; id < n; ++id) {
        m.particles.species[id] = m_catalogue.species(id);
        m.particles.radius[id] = static_cast<float>(m_catalogue.body(id).radius);
    }
    return m;
}

double Simulation::open_contact_energy() const {
    return m_contacts.open_energy();
}

std::size_t Simulation::open_contacts() const {
    if (m_domain == nullptr || m_domain->pair_mask() == nullptr) {
        return m_contacts.open_contacts();
    }
    // On ranks: those this rank evaluates (it may hold stale copies of other ranks' records).
    return open_contact_ids().size();
}

std::vector<schema::EventIds> Simulation::open_contact_ids() const {
    const std::uint8_t* pair_mask = m_domain != nullptr ? m_domain->pair_mask() : nullptr;
    const std::uint8_t* particle_mask = m_domain != nullptr ? m_domain->particle_mask() : nullptr;
    std::vector<schema::EventIds> out;
    const auto pairs = m_neighbours.pairs();
    for (std::size_t k = 0; k < m_contacts.slot.size() && k < pairs.size(); ++k) {
        if (m_contacts.slot[k] >= 0 && (pair_mask == nullptr || pair_mask[k] != 0)) {
            const std::uint32_t a = m_p.id[pairs[k].i];
            const std::uint32_t b = m_p.id[pairs[k].j];
            out.push_back({std::min(a, b), std::max(a, b)});
        }
    }
    for (std::size_t i = 0; i < m_contacts.walls.active.size(); ++i) {
        for (std::uint32_t w = 0; w < kWallCount; ++w) {
            if ((m_contacts.walls.active[i] & (1U << w)) != 0 &&
                (particle_mask == nullptr || particle_mask[i] != 0)) {
                out.push_back({m_p.id[i], schema::kWallId - w});
            }
        }
    }
    return out;
}

} // namespace drumbeat::sim
