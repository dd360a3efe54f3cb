#include "drumbeat/schema/scene.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/pair_table.hpp"

#include <fmt/format.h>
#include <numbers>

namespace drumbeat::schema {

double Scene::stiffness_scale() const {
    if (!stiffness.shear_modulus) {
        return 1.0;
    }
    const int ref = stiffness.material >= 0 ? stiffness.material
                                            : (species.empty() ? -1 : species.front().material);
    if (ref < 0 || ref >= static_cast<int>(materials.size())) {
        throw InternalError("stiffness reference material is not set");
    }
    return *stiffness.shear_modulus / materials[static_cast<std::size_t>(ref)].shear_modulus;
}

double Scene::used_shear_modulus(int material) const {
    return materials.at(static_cast<std::size_t>(material)).shear_modulus * stiffness_scale();
}

const InteractionSpec& Scene::interaction(int a, int b) const {
    for (const auto& it : interactions) {
        if ((it.first == a && it.second == b) || (it.first == b && it.second == a)) {
            return it;
        }
    }
    throw InternalError(fmt::format("scene has no interaction for species pair ({}, {})", a, b));
}

double Scene::drum_omega() const {
    return drum.speed_rpm * 2.0 * std::numbers::pi / 60.0;
}

std::vector<std::string> Scene::species_names() const {
    std::vector<std::string> names;
    names.reserve(species.size());
    for (const auto& s : species) {
        names.push_back(s.name);
    }
    return names;
}

} // namespace drumbeat::schema
