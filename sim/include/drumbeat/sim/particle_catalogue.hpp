#pragma once
/// @file particle_catalogue.hpp
/// ParticleCatalogue: what never changes about a particle, by id: its species, and per species
/// the radius r (m), mass m (kg), 1/m (1/kg) and 1/I (1/(kg·m²)) with I = (2/5) m r² (a solid
/// sphere: the values ParticleState::add computes).
///
/// ParticleState holds a particle's static properties beside its state, in index order. A rank
/// of a decomposed run (docs/MPI.md) needs them for particles its arrays may not hold: one that
/// enters its list region, and every particle for rank 0's frames, ledger rows and checkpoints.
/// One byte a particle here gives them all.
#include "drumbeat/sim/particle_state.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace drumbeat::sim {

class ParticleCatalogue {
public:
    struct Body {
        double radius = 0, mass = 0, inv_mass = 0, inv_inertia = 0;
    };

    /// The next id (size() before the call) is of species `species`, radius r (m), mass m (kg).
    /// InternalError if the species has other values already.
    void add(std::uint8_t species, double r, double m);
    /// Every particle of `p` (which holds all of them, in any index order, ids 0..N−1): their
    /// species and static values. SchemaMismatch naming the id and array when two particles of
    /// one species differ in radius, mass, 1/m or 1/I (a catalogue keeps one body a species).
    void assign(const ParticleState& p);
    /// The same from arrays by row (a checkpoint's, of every particle).
    void assign(std::span<const std::uint32_t> id, std::span<const std::uint8_t> species,
                std::span<const double> radius, std::span<const double> mass,
                std::span<const double> inv_mass, std::span<const double> inv_inertia);
    [[nodiscard]] std::size_t size() const noexcept { return m_species.size(); }
    [[nodiscard]] std::uint8_t species(std::uint32_t id) const { return m_species[id]; }
    [[nodiscard]] const Body& body(std::uint32_t id) const { return m_bodies[m_species[id]]; }
    /// By id.
    [[nodiscard]] std::span<const std::uint8_t> species() const noexcept { return m_species; }
    /// One static value of every particle, by id (e.g. &Body::radius).
    [[nodiscard]] std::vector<double> values(double Body::*field) const;
    /// The largest radius of the run's particles (m; 0 with none).
    [[nodiscard]] double max_radius() const noexcept;

private:
    std::vector<std::uint8_t> m_species; ///< by id
    std::vector<Body> m_bodies;          ///< by species index
    std::vector<std::uint8_t> m_known;   ///< by species index: m_bodies set
};

} // namespace drumbeat::sim
