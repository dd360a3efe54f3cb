#include "drumbeat/schema/scene_figures.hpp"

#include "drumbeat/schema/collision_event.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/pair_table.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numbers>

namespace drumbeat::schema {

namespace {

constexpr double kPi = std::numbers::pi;

double sphere_volume(double diameter) {
    return kPi * diameter * diameter * diameter / 6.0;
}

/// ceil(duration / dt), forgiving round-off when duration is an exact multiple of dt; as a double
/// so that a count past every integer range is still a number (check_steps refuses it).
double step_count(double duration, double dt) {
    if (!(duration > 0) || !(dt > 0)) {
        return 0;
    }
    return std::ceil(duration / dt * (1 - 1e-12));
}

std::uint64_t steps_for(double duration, double dt) {
    const double n = step_count(duration, dt);
    // 1.8e19 < 2^64: the cast is defined below it (check_steps refuses far less anyway)
    return n < 1.8e19 ? static_cast<std::uint64_t>(n) : std::numeric_limits<std::uint64_t>::max();
}

} // namespace

double SceneFigures::rayleigh_time(double radius, double density, double shear_modulus,
                                   double poisson) {
    return kPi * radius * std::sqrt(density / shear_modulus) / (0.1631 * poisson + 0.8766);
}

double SceneFigures::hertz_contact_time(double m_star, double r_star, double e_star, double speed) {
    return 2.8682 * std::pow(m_star * m_star / (r_star * e_star * e_star * speed), 0.2);
}

double SceneFigures::hertz_peak_overlap(double m_star, double r_star, double e_star, double speed) {
    return std::pow(15.0 * m_star * speed * speed / (16.0 * e_star * std::sqrt(r_star)), 0.4);
}

double SceneFigures::beta(double restitution) {
    const double l = std::log(restitution);
    return l / std::sqrt(l * l + kPi * kPi);
}

double SceneFigures::young_modulus(double shear_modulus, double poisson) {
    return 2.0 * shear_modulus * (1.0 + poisson);
}

double SceneFigures::effective_young(double g1, double nu1, double g2, double nu2) {
    return 1.0 / ((1.0 - nu1 * nu1) / young_modulus(g1, nu1) +
                  (1.0 - nu2 * nu2) / young_modulus(g2, nu2));
}

double SceneFigures::effective_shear(double g1, double nu1, double g2, double nu2) {
    return 1.0 / ((2.0 - nu1) / g1 + (2.0 - nu2) / g2);
}

SceneFigures::SceneFigures(const Scene& scene, std::optional<double> impact_speed) {
    if (scene.species.empty() || scene.materials.empty()) {
        throw InternalError("SceneFigures needs a loaded scene with species and materials");
    }
    m_stiffness_scale = scene.stiffness_scale();
    const int ref =
        scene.stiffness.material >= 0 ? scene.stiffness.material : scene.species.front().material;
    const auto& ref_mat = scene.materials.at(static_cast<std::size_t>(ref));
    m_stiff_mat = ref_mat.name;
    m_true_g = ref_mat.shear_modulus;
    m_used_g = scene.used_shear_modulus(ref);

    count_particles(scene);

    m_rayleigh_time = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < scene.species.size(); ++k) {
        const auto& sp = scene.species[k];
        const auto& mat = scene.materials.at(static_cast<std::size_t>(sp.material));
        auto& f = m_species[k];
        f.rayleigh_time = rayleigh_time(f.radius, mat.density,
                                        scene.used_shear_modulus(sp.material), mat.poisson);
        m_rayleigh_time = std::min(m_rayleigh_time, f.rayleigh_time);
    }
    m_explicit_step = scene.time.step.has_value();
    m_time_step = m_explicit_step ? *scene.time.step : scene.time.step_fraction * m_rayleigh_time;
    check_steps(scene);
    m_steps = steps_for(scene.time.duration, m_time_step);
    m_settle_steps = steps_for(scene.time.settle_time, m_time_step);

    const double shell = scene.drum_omega() * 0.5 * scene.drum.diameter;
    m_impact_speed = impact_speed.value_or(std::max(shell, 1.0));
    if (!(m_impact_speed > 0)) {
        throw ConfigError("", fmt::format("impact speed {} m/s; allowed: > 0", m_impact_speed));
    }
    pair_figures(scene);

    const double g = std::hypot(scene.gravity[0], scene.gravity[1], scene.gravity[2]);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    double d_max = 0;
    for (const auto& sp : scene.species) {
        d_max = std::max(d_max, sp.diameter);
    }
    const double omega = scene.drum_omega();
    m_froude = g > 0 ? omega * omega * 0.5 * scene.drum.diameter / g : nan;
    m_critical_rpm =
        g > 0 ? 60.0 / (2.0 * kPi) * std::sqrt(2.0 * g / (scene.drum.diameter - d_max)) : nan;
    if (g == 0 && omega > 0) {
        m_warnings.push_back("gravity is 0 but the drum rotates: no cascading bed will form");
    }
    estimates(scene);
}

void SceneFigures::count_particles(const Scene& scene) {
    const double r = 0.5 * scene.drum.diameter;
    m_drum_volume = kPi * r * r * scene.drum.length;
    m_species.resize(scene.species.size());
    for (std::size_t k = 0; k < scene.species.size(); ++k) {
        const auto& sp = scene.species[k];
        const auto& mat = scene.materials.at(static_cast<std::size_t>(sp.material));
        m_species[k].name = sp.name;
        m_species[k].radius = 0.5 * sp.diameter;
        m_species[k].mass = mat.density * sphere_volume(sp.diameter);
    }
    m_random_fill = scene.particles.empty();
    if (!scene.particles.empty()) {
        for (const auto& p : scene.particles) {
            ++m_species.at(static_cast<std::size_t>(p.species)).count;
        }
    } else {
        const double solids =
            scene.composition.packing_fraction * scene.composition.fill_fraction * m_drum_volume;
        for (std::size_t k = 0; k < scene.species.size(); ++k) {
            const double share =
                k < scene.composition.volume_share.size() ? scene.composition.volume_share[k] : 0.0;
            const double n = solids * share / sphere_volume(scene.species[k].diameter);
            if (!(n <= static_cast<double>(kMaxParticles))) {
                const double d_min =
                    std::cbrt(6.0 * solids * share / (kPi * static_cast<double>(kMaxParticles)));
                throw ConfigError(
                    fmt::format("/species/{}/diameter", k),
                    fmt::format(
                        "species \"{}\" (diameter {} m) gives {:.4g} particles at this fill; "
                        "allowed: at most {} particles in a scene, i.e. a diameter >= "
                        "{:.3g} m for this drum and fill (or a smaller drum or "
                        "composition.fill_fraction)",
                        scene.species[k].name, scene.species[k].diameter, n, kMaxParticles, d_min));
            }
            m_species[k].count = static_cast<std::size_t>(std::llround(n));
            if (share > 0 && m_species[k].count == 0) {
                m_warnings.push_back(fmt::format(
                    "species {} has a volume share of {:.3g} but the fill gives it no particle",
                    scene.species[k].name, share));
            }
        }
    }
    for (const auto& f : m_species) {
        m_total_count += f.count;
    }
    if (m_total_count > kMaxParticles) {
        throw ConfigError(scene.particles.empty() ? "/composition/fill_fraction" : "/particles",
                          fmt::format("the scene has {} particles; allowed: at most {} particles "
                                      "in a scene",
                                      m_total_count, kMaxParticles));
    }
    for (const auto& f : m_species) {
        m_total_mass += static_cast<double>(f.count) * f.mass;
        m_solid_volume += static_cast<double>(f.count) * sphere_volume(2 * f.radius);
    }
}

void SceneFigures::pair_figures(const Scene& scene) {
    const PairTable table(scene.species_names());
    const auto& drum = scene.materials.at(static_cast<std::size_t>(scene.drum.material));
    const double g_drum = scene.used_shear_modulus(scene.drum.material);
    for (const auto& entry : table.entries()) {
        const auto& si = scene.species.at(static_cast<std::size_t>(entry.first));
        const auto& mi = scene.materials.at(static_cast<std::size_t>(si.material));
        const double gi = scene.used_shear_modulus(si.material);
        const auto& fi = m_species[static_cast<std::size_t>(entry.first)];
        PairFigures p;
        p.name = entry.name;
        p.first = entry.first;
        p.second = entry.second;
        double r_small = fi.radius;
        if (entry.second == kWallSpecies) {
            p.e_star = effective_young(gi, mi.poisson, g_drum, drum.poisson);
            p.g_star = effective_shear(gi, mi.poisson, g_drum, drum.poisson);
            p.r_star = fi.radius;
            p.m_star = fi.mass;
        } else {
            const auto& sj = scene.species.at(static_cast<std::size_t>(entry.second));
            const auto& mj = scene.materials.at(static_cast<std::size_t>(sj.material));
            const double gj = scene.used_shear_modulus(sj.material);
            const auto& fj = m_species[static_cast<std::size_t>(entry.second)];
            p.e_star = effective_young(gi, mi.poisson, gj, mj.poisson);
            p.g_star = effective_shear(gi, mi.poisson, gj, mj.poisson);
            p.r_star = 1.0 / (1.0 / fi.radius + 1.0 / fj.radius);
            p.m_star = 1.0 / (1.0 / fi.mass + 1.0 / fj.mass);
            r_small = std::min(fi.radius, fj.radius);
        }
        p.restitution = scene.interaction(entry.first, entry.second).restitution;
        p.beta = beta(p.restitution);
        p.contact_time = hertz_contact_time(p.m_star, p.r_star, p.e_star, m_impact_speed);
        p.steps_per_contact = p.contact_time / m_time_step;
        p.peak_overlap = hertz_peak_overlap(p.m_star, p.r_star, p.e_star, m_impact_speed);
        p.overlap_fraction = p.peak_overlap / r_small;
        if (p.steps_per_contact < kMinStepsPerContact) {
            m_warnings.push_back(fmt::format(
                "{}: {:.1f} steps per contact at {:.3g} m/s (< {:.0f}): lower step_fraction or "
                "the time step",
                p.name, p.steps_per_contact, m_impact_speed, kMinStepsPerContact));
        }
        if (p.overlap_fraction > kMaxOverlapFraction) {
            m_warnings.push_back(fmt::format(
                "{}: peak overlap {:.2f} % of the smaller radius at {:.3g} m/s (> {:.0f} %): the "
                "stiffness is too soft",
                p.name, 100 * p.overlap_fraction, m_impact_speed, 100 * kMaxOverlapFraction));
        }
        m_pairs.push_back(p);
    }
}

void SceneFigures::estimates(const Scene& scene) {
    const double n = static_cast<double>(m_total_count);
    m_events_per_s = n * kContactsPerParticle / scene.output.segment_interval;
    const double events = m_events_per_s * scene.time.duration;
    const double frames = std::floor(scene.time.duration / scene.output.frame_interval) + 1;
    // at most one frame per step (Simulation::run), and saturated rather than undefined
    m_frames = static_cast<std::size_t>(
        std::min({frames, static_cast<double>(m_steps) + 1, static_cast<double>(kMaxSteps) + 1}));
    m_file_bytes = events * static_cast<double>(sizeof(CollisionEvent)) +
                   static_cast<double>(m_frames) * n * kBytesPerFrameParticle;
}

void SceneFigures::check_steps(const Scene& scene) const {
    const double dt = m_time_step;
    const double limit = static_cast<double>(kMaxSteps);
    if (!(dt > 0) || !std::isfinite(dt)) {
        throw ConfigError(m_explicit_step ? "/time/step" : "/time/step_fraction",
                          fmt::format("time step {} s (from T_Rayleigh {} s); allowed: a finite "
                                      "time step > 0",
                                      dt, m_rayleigh_time));
    }
    struct Span {
        const char* key;
        const char* pointer;
        double value;
    };
    std::vector<Span> spans = {{"time.duration", "/time/duration", scene.time.duration}};
    if (scene.particles.empty()) { // only a random fill settles
        spans.push_back({"time.settle_time", "/time/settle_time", scene.time.settle_time});
    }
    const double default_dt = scene.time.step_fraction * m_rayleigh_time;
    for (const auto& s : spans) {
        const double n = step_count(s.value, dt);
        if (n <= limit) {
            continue;
        }
        // Blame the explicit step when the default step would have been fine for this time.
        if (m_explicit_step && step_count(s.value, default_dt) <= limit) {
            throw ConfigError(
                "/time/step",
                fmt::format("time step {} s needs {:.4g} steps for {} = {} s; allowed: at most "
                            "{:g} steps, i.e. time.step >= {:.4g} s for this {}",
                            dt, n, s.key, s.value, limit, s.value / limit, s.key));
        }
        throw ConfigError(
            s.pointer,
            fmt::format("{} = {} s needs {:.4g} steps of {:.4g} s{}; allowed: at "
                        "most {:g} steps, i.e. {} <= {:.4g} s with this time step",
                        s.key, s.value, n, dt,
                        m_explicit_step ? "" : " (time.step_fraction x the smallest Rayleigh time)",
                        limit, s.key, limit * dt));
    }
}

double SceneFigures::estimated_run_bytes() const noexcept {
    return static_cast<double>(m_total_count) * kRunBytesPerParticle;
}

void SceneFigures::check_memory(double available_bytes) const {
    const double need = estimated_run_bytes();
    if (need <= available_bytes) {
        return;
    }
    constexpr double gib = 1024.0 * 1024.0 * 1024.0;
    throw ConfigError(m_random_fill ? "/composition/fill_fraction" : "/particles",
                      fmt::format("{} particles need about {:.3g} GiB ({} B each) but this "
                                  "machine has {:.3g} GiB; allowed: at most {:.0f} particles here "
                                  "(fewer or larger particles)",
                                  m_total_count, need / gib, kRunBytesPerParticle,
                                  available_bytes / gib,
                                  std::floor(available_bytes / kRunBytesPerParticle)));
}

const PairFigures& SceneFigures::worst_pair() const {
    if (m_pairs.empty()) {
        throw InternalError("SceneFigures has no pairs");
    }
    return *std::min_element(m_pairs.begin(), m_pairs.end(), [](const auto& a, const auto& b) {
        return a.steps_per_contact < b.steps_per_contact;
    });
}

} // namespace drumbeat::schema
