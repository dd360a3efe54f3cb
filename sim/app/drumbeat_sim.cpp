/// drumbeat-sim SCENE.json [--out RUN.h5] [--stream ENDPOINT] [--duration S] [--set KEY=VALUE]...
///              [--check]                                                       (DESIGN §7)
/// --check loads the scene (with overrides), prints the derived figures and exits 0.
/// Exit codes: 0 success, 2 bad input (one line "drumbeat-sim: error: <file>: <pointer>: <message>"
/// on stderr first), 1 anything else.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/scene_figures.hpp"
#include "drumbeat/schema/scene_loader.hpp"

#include <CLI/CLI.hpp>
#include <cmath>
#include <exception>
#include <fmt/format.h>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace {

using drumbeat::schema::Scene;
using drumbeat::schema::SceneFigures;

struct Options {
    std::string scene;
    std::string out;
    std::vector<std::string> streams;
    std::optional<double> duration;
    std::vector<std::string> overrides;
    std::optional<double> impact_speed;
    bool check = false;
};

/// "drumbeat-sim: error: <file>: <pointer>: <message>" from a ConfigError whose message starts
/// with its source name (SceneLoader's convention).
std::string config_line(const drumbeat::ConfigError& e, const std::string& file) {
    std::string msg = e.what();
    const std::string& ptr = e.pointer();
    if (!ptr.empty() && msg.rfind(ptr + ": ", 0) == 0) {
        msg.erase(0, ptr.size() + 2);
    }
    if (msg.rfind(file + ": ", 0) == 0) {
        msg.erase(0, file.size() + 2);
    }
    if (ptr.empty()) {
        return fmt::format("drumbeat-sim: error: {}: {}", file, msg);
    }
    return fmt::format("drumbeat-sim: error: {}: {}: {}", file, ptr, msg);
}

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

std::string bytes(double b) {
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
    int k = 0;
    while (b >= 1024 && k < 4) {
        b /= 1024;
        ++k;
    }
    return fmt::format("{:.3g} {}", b, units[k]);
}

void print_check(const std::string& file, const Scene& scene, const SceneFigures& f) {
    fmt::print("scene      {} ({})\n", scene.name, file);
    fmt::print("drum       D = {} m, L = {} m, {} rpm; Froude {}; critical speed {} rpm\n",
               scene.drum.diameter, scene.drum.length, scene.drum.speed_rpm,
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
    fmt::print("  events/s ~ {:.3g}; events ~ {:.3g}; file ~ {} ({} frames every {} s)\n",
               f.estimated_events_per_second(),
               f.estimated_events_per_second() * scene.time.duration,
               bytes(f.estimated_file_bytes()), f.frame_count(), scene.output.frame_interval);
    fmt::print("\nwarnings   {}\n", f.warnings().size());
    for (const auto& w : f.warnings()) {
        fmt::print("  warning: {}\n", w);
    }
}

int run(const Options& o) {
    std::vector<std::string> overrides = o.overrides;
    if (o.duration) {
        overrides.push_back(fmt::format("time.duration={}", *o.duration));
    }
    const Scene scene = drumbeat::schema::SceneLoader::load_file(o.scene, overrides);
    if (o.check) {
        const SceneFigures figures(scene, o.impact_speed);
        print_check(o.scene, scene, figures);
        return 0;
    }
    std::cerr << "drumbeat-sim: running is not implemented yet (use --check)\n";
    return 1;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"drumbeat-sim: DEM rotating drum with an event log of collision energies"};
    Options o;
    app.add_option("scene", o.scene, "scene file (JSON, docs/SCENE_FORMAT.md)")->required();
    app.add_option("--out", o.out, "HDF5 run file to write");
    app.add_option("--stream", o.streams, "ZeroMQ endpoint to stream events to (repeatable)");
    app.add_option("--duration", o.duration, "override time.duration (s)");
    app.add_option("--set", o.overrides, "override a scene key: KEY=VALUE (repeatable)");
    app.add_option("--impact-speed", o.impact_speed,
                   "impact speed for --check contact figures (m/s; default max(wD/2, 1))");
    app.add_flag("--check", o.check, "validate the scene, print derived figures, exit");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) {
            return app.exit(e);
        }
        std::cerr << "drumbeat-sim: error: " << e.what() << "\n";
        return 2;
    }
    try {
        return run(o);
    } catch (const drumbeat::ConfigError& e) {
        std::cerr << config_line(e, o.scene) << "\n";
        return 2;
    } catch (const drumbeat::IoError& e) {
        std::cerr << "drumbeat-sim: error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "drumbeat-sim: error: " << e.what() << "\n";
        return 1;
    }
}
