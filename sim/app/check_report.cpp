#include "check_report.hpp"

#include <cmath>
#include <fmt/format.h>

namespace drumbeat::sim::app {

using schema::Scene;
using schema::SceneFigures;

namespace {

std::string bytes(double b);

/// Measured on disk, paper-F10-n40 run repacked into each setting (docs/PERFORMANCE.md, "Bytes
/// per event"): bytes per event of the event columns and the frames' compressed / raw size, per
/// output.compression. A compressed file written live is larger (dead space of its flushes,
/// docs/DECISIONS.md item 8).
struct DiskRate {
    double event_bytes;
    double frame_ratio;
};

DiskRate disk_rate(schema::Compression c) {
    using C = schema::Compression;
    switch (c) {
    case C::none:
        return {42.0, 1.0};
    case C::deflate:
        return {25.29, 0.847};
    case C::lz4:
        return {30.44, 1.0};
    case C::shuffle_lz4:
        return {27.72, 0.896};
    case C::blosc_lz4:
        return {27.96, 0.906};
    case C::blosc_bitshuffle_lz4:
        return {27.06, 0.878};
    case C::blosc_zstd:
        return {24.97, 0.839};
    }
    return {42.0, 1.0};
}

} // namespace

std::string si(double v, const char* unit) {
    if (!std::isfinite(v)) {
        return "n/a";
    }
    const double a = std::fabs(v);
    if (a != 0 && a < 1e-3) {
        return a < 1e-6 ? fmt::format("{:.4g} n{}", v * 1e9, unit)
                        : fmt::format("{:.4g} µ{}", v * 1e6, unit);
    }
    if (a != 0 && a < 1) {
        return fmt::format("{:.4g} m{}", v * 1e3, unit);
    }
    return fmt::format("{:.4g} {}", v, unit);
}

void print_check(const std::string& file, const Scene& scene, const SceneFigures& f) {
    fmt::print("scene      {} ({})\n", scene.name, file);
    fmt::print("drum       D = {} m, L = {} m, {} rpm{}; Froude {}; critical speed {} rpm\n",
               scene.drum.diameter, scene.drum.length, scene.drum.speed_rpm,
               scene.drum.spin_up > 0
                   ? fmt::format(" reached after a {} s spin-up", scene.drum.spin_up)
                   : std::string(),
               std::isfinite(f.froude()) ? fmt::format("{:.3g}", f.froude()) : "n/a (g = 0)",
               std::isfinite(f.critical_rpm()) ? fmt::format("{:.1f}", f.critical_rpm()) : "n/a");
    fmt::print("\nparticles  {}\n", scene.particles.empty() ? "random fill" : "explicit list");
    fmt::print("  {:<12} {:>10} {:>10} {:>12} {:>12}\n", "species", "diameter", "count",
               "mass each", "T_Rayleigh");
    for (const auto& s : f.species()) {
        fmt::print("  {:<12} {:>10} {:>10} {:>12} {:>12}\n", s.name, si(2 * s.radius, "m"), s.count,
                   fmt::format("{:.4g} kg", s.mass), si(s.rayleigh_time, "s"));
    }
    fmt::print("particles total: {} ({:.4g} kg, solids {:.4g} m^3 of drum {:.4g} m^3)\n",
               f.total_count(), f.total_mass(), f.solid_volume(), f.drum_volume());
    fmt::print("\nstiffness  {}: true G {:.4g} Pa, used G {:.4g} Pa (scale {:.4g}, every "
               "material)\n",
               f.stiffness_material(), f.true_shear_modulus(), f.used_shear_modulus(),
               f.stiffness_scale());
    fmt::print("time step  dt = {}{}; T_Rayleigh (min) = {}\n", si(f.time_step(), "s"),
               f.explicit_step()
                   ? " (explicit)"
                   : fmt::format(" ({:.3g} x T_R)", f.time_step() / f.rayleigh_time()),
               si(f.rayleigh_time(), "s"));
    fmt::print("steps      {} for {} s of rotation (+ {} settling)\n", f.steps_for_duration(),
               scene.time.duration, f.steps_for_settling());
    fmt::print("\ncontacts at impact speed {:.3g} m/s (elastic Hertz)\n", f.impact_speed());
    fmt::print("  {:<18} {:>6} {:>9} {:>10} {:>10} {:>9} {:>10} {:>9} {:>8}\n", "pair", "e", "beta",
               "E*", "R*", "m*", "t_c", "steps/tc", "overlap");
    for (const auto& p : f.pairs()) {
        fmt::print("  {:<18} {:>6.4g} {:>9.4f} {:>10} {:>10} {:>9.3g} {:>10} {:>9.1f} {:>7.2f}%\n",
                   p.name, p.restitution, p.beta, si(p.e_star, "Pa"), si(p.r_star, "m"), p.m_star,
                   si(p.contact_time, "s"), p.steps_per_contact, 100 * p.overlap_fraction);
    }
    const auto& worst = f.worst_pair();
    fmt::print("worst pair: {} with {:.1f} steps per contact\n", worst.name,
               worst.steps_per_contact);
    fmt::print("\nestimate   (assumes {} contacts per particle, each emitting one event per "
               "segment interval {} s; impacts add more)\n",
               SceneFigures::kContactsPerParticle, scene.output.segment_interval);
    // The file at the chosen compression's measured bytes per event (SceneFigures counts the
    // raw 40-byte records).
    const double events = f.estimated_events_per_second() * scene.time.duration;
    const DiskRate rate = disk_rate(scene.output.compression);
    const double file_bytes = events * rate.event_bytes + static_cast<double>(f.frame_count()) *
                                                              static_cast<double>(f.total_count()) *
                                                              SceneFigures::kBytesPerFrameParticle *
                                                              rate.frame_ratio;
    fmt::print("  events/s ~ {:.3g}; events ~ {:.3g}; file ~ {} ({} frames every {} s; {}: "
               "{:.3g} B/event)\n",
               f.estimated_events_per_second(), events, bytes(file_bytes), f.frame_count(),
               scene.output.frame_interval, schema::compression_name(scene.output.compression),
               rate.event_bytes);
    if (scene.output.compression != schema::Compression::none) {
        fmt::print("  (that is the size after `drumbeat-analyze repack`; written live, every flush "
                   "leaves a dead copy of the last compressed chunk: docs/DECISIONS.md item 8)\n");
    }
    fmt::print("  memory ~ {} for the run ({} B per particle)\n", bytes(f.estimated_run_bytes()),
               SceneFigures::kRunBytesPerParticle);
    fmt::print("\nwarnings   {}\n", f.warnings().size());
    for (const auto& w : f.warnings()) {
        fmt::print("  warning: {}\n", w);
    }
}

namespace {

std::string bytes(double b) {
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
    int k = 0;
    while (b >= 1024 && k < 4) {
        b /= 1024;
        ++k;
    }
    return fmt::format("{:.3g} {}", b, units[k]);
}

} // namespace

} // namespace drumbeat::sim::app
