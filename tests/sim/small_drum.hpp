#pragma once
/// The small rotating drum of the sim tests (drum_simulation_test.cpp, threads_test.cpp).
#include "drumbeat/sim/simulation.hpp"
#include "scene_builders.hpp"

#include <cmath>

namespace drumbeat::test {

/// D = 0.1 m, L = 0.03 m at 60 rpm, G scaled to 5e7 Pa; 6 mm beads on a square lattice in the
/// lower part and 12 mm beads above them (~400 particles).
inline schema::Scene small_drum_scene() {
    auto s = paper_scene(0.1, 0.03, 60.0, 5e7);
    s.output.frame_interval = 0.05;
    s.output.segment_interval = 0.01;
    return s;
}

inline void fill_lattice(sim::Simulation& sim, const schema::Scene& scene) {
    const double big_r = 0.5 * scene.drum.diameter;
    const auto place = [&](int species, double d, double y_min, double y_max) {
        const double pitch = 1.1 * d;
        for (double z = 0.5 * pitch; z + 0.5 * pitch <= scene.drum.length; z += pitch) {
            for (double y = y_min; y <= y_max; y += pitch) {
                for (double x = -big_r; x <= big_r; x += pitch) {
                    if (std::hypot(x, y) + 0.5 * pitch < big_r) {
                        sim.add_particle(species, sim::Vec3(x, y, z));
                    }
                }
            }
        }
    };
    place(0, 0.006, -big_r, 0.0);
    place(1, 0.012, 0.01, 0.03);
}

} // namespace drumbeat::test
