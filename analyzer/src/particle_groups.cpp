#include "drumbeat/analyzer/particle_groups.hpp"

#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <numbers>

namespace drumbeat::analyzer {

ParticleGroups::ParticleGroups(const schema::RunMeta& meta) {
    const auto& table = meta.particles;
    if (!table.radius.empty() && table.radius.size() != table.species.size()) {
        throw SchemaMismatch(fmt::format("particle table has {} species entries but {} radii",
                                         table.species.size(), table.radius.size()));
    }
    for (const auto& s : meta.species) {
        if (s.role == "media") {
            m_media_diameter = std::max(m_media_diameter, s.diameter);
        }
    }
    m_role.reserve(table.size());
    m_volume.reserve(table.size());
    for (std::size_t p = 0; p < table.size(); ++p) {
        const std::size_t s = table.species[p];
        if (s >= meta.species.size()) {
            throw SchemaMismatch(fmt::format("particle {} has species {}; the run has {} species",
                                             p, s, meta.species.size()));
        }
        const auto& info = meta.species[s];
        const ParticleRole role = info.role == "media"      ? ParticleRole::media
                                  : info.role == "abrasive" ? ParticleRole::abrasive
                                                            : ParticleRole::other;
        const double r =
            table.radius.empty() ? 0.5 * info.diameter : static_cast<double>(table.radius[p]);
        m_role.push_back(role);
        m_volume.push_back(4.0 / 3.0 * std::numbers::pi * r * r * r);
        if (role != ParticleRole::other) {
            ++m_counted;
        }
    }
}

} // namespace drumbeat::analyzer
