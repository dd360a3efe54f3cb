#pragma once
// The placement drumbeat-sim makes for a scene's particle counts from its seed (DrumFiller), the
// same on every rank: the starting bed of the MPI tests.
#include "drumbeat/schema/scene.hpp"
#include "drumbeat/schema/scene_figures.hpp"
#include "drumbeat/sim/drum_filler.hpp"

#include <cstddef>
#include <vector>

namespace drumbeat::test {

inline std::vector<sim::Placement> fill_from_seed(const schema::Scene& scene) {
    const schema::SceneFigures figures(scene);
    std::vector<double> diameters;
    std::vector<std::size_t> counts;
    for (std::size_t k = 0; k < scene.species.size(); ++k) {
        diameters.push_back(scene.species[k].diameter);
        counts.push_back(figures.species()[k].count);
    }
    return sim::DrumFiller().fill(scene.drum.diameter, scene.drum.length, diameters, counts,
                                  scene.seed);
}

} // namespace drumbeat::test
