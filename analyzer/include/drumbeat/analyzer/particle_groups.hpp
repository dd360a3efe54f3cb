#pragma once
/// @file particle_groups.hpp
/// Per-particle facts the segregation and normalisation code needs, from the run's particle
/// table (`/particles/species`, `/particles/radius`) and species table (`/meta/species`):
/// role (media, abrasive, other), volume V = (4/3)·π·r³ (m³; r from the particle table, or half
/// the species diameter when the table has no radii).
#include "drumbeat/schema/run_meta.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace drumbeat::analyzer {

enum class ParticleRole : std::uint8_t { media, abrasive, other };

class ParticleGroups {
public:
    /// Throws SchemaMismatch if a particle names an unknown species or radii and species differ
    /// in length.
    explicit ParticleGroups(const schema::RunMeta& meta);

    [[nodiscard]] std::size_t size() const noexcept { return m_role.size(); }
    [[nodiscard]] ParticleRole role(std::size_t p) const noexcept { return m_role[p]; }
    [[nodiscard]] bool is_media(std::size_t p) const noexcept {
        return m_role[p] == ParticleRole::media;
    }
    /// Media or abrasive: the "related objects" N_obj of RRTE counts these.
    [[nodiscard]] bool counted(std::size_t p) const noexcept {
        return m_role[p] != ParticleRole::other;
    }
    [[nodiscard]] double volume(std::size_t p) const noexcept { return m_volume[p]; }
    /// Number of media + abrasive particles in the run.
    [[nodiscard]] std::size_t counted_total() const noexcept { return m_counted; }
    /// Diameter of the media species (the largest if several), 0 if none.
    [[nodiscard]] double media_diameter() const noexcept { return m_media_diameter; }

private:
    std::vector<ParticleRole> m_role;
    std::vector<double> m_volume;
    std::size_t m_counted = 0;
    double m_media_diameter = 0.0;
};

} // namespace drumbeat::analyzer
