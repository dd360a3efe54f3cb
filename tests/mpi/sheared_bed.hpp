#pragma once
// The bed of the MPI tests: a scene's drum filled from its seed and settled in one process, then
// given an axial velocity of ±0.4 m/s by particle (+ for even ids, − for odd) so that the
// charge shears along the axis and particles cross the slab faces. By id; the same on every
// rank (each rank computes it alone).
#include "drumbeat/sim/drum_filler.hpp"
#include "drumbeat/sim/simulation.hpp"

#include <vector>

namespace drumbeat::sim::test {

struct ShearedBed {
    std::vector<int> species;
    std::vector<Vec3> x, v, w;
};

inline ShearedBed sheared_bed(const schema::Scene& scene, const SimulationOptions& options,
                              double settle_time) {
    Simulation sim(scene, options);
    for (const auto& p : DrumFiller().fill(scene)) {
        sim.add_particle(p.species, p.position);
    }
    sim.settle(settle_time);
    ShearedBed out;
    const std::size_t n = sim.size();
    out.species.resize(n);
    out.x.resize(n);
    out.v.resize(n);
    out.w.resize(n);
    for (std::size_t i = 0; i < sim.held(); ++i) {
        const std::uint32_t id = sim.ids()[i];
        out.species[id] = sim.catalogue().species(id);
        out.x[id] = sim.positions()[i];
        out.v[id] = sim.velocities()[i] + Vec3(0, 0, id % 2 == 0 ? 0.4 : -0.4);
        out.w[id] = sim.angular_velocities()[i];
    }
    return out;
}

/// The bed's particles added to `sim` in id order.
inline void place(Simulation& sim, const ShearedBed& bed) {
    for (std::size_t id = 0; id < bed.x.size(); ++id) {
        sim.add_particle(bed.species[id], bed.x[id], bed.v[id], bed.w[id]);
    }
}

} // namespace drumbeat::sim::test
