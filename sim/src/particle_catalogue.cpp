#include "drumbeat/sim/particle_catalogue.hpp"

#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace drumbeat::sim {

namespace {
bool same(const ParticleCatalogue::Body& a, const ParticleCatalogue::Body& b) noexcept {
    return a.radius == b.radius && a.mass == b.mass && a.inv_mass == b.inv_mass &&
           a.inv_inertia == b.inv_inertia;
}
} // namespace

void ParticleCatalogue::add(std::uint8_t species, double r, double m) {
    const Body body{r, m, 1.0 / m, 1.0 / (0.4 * m * r * r)}; // as ParticleState::add
    if (species >= m_bodies.size()) {
        m_bodies.resize(species + 1U);
        m_known.resize(species + 1U, 0);
    }
    if (m_known[species] != 0 && !same(m_bodies[species], body)) {
        throw InternalError(fmt::format("particle {} of species {} has another radius or mass "
                                        "than the species' earlier particles",
                                        m_species.size(), species));
    }
    m_bodies[species] = body;
    m_known[species] = 1;
    m_species.push_back(species);
}

std::vector<double> ParticleCatalogue::values(double Body::*field) const {
    std::vector<double> out(m_species.size());
    for (std::size_t id = 0; id < out.size(); ++id) {
        out[id] = m_bodies[m_species[id]].*field;
    }
    return out;
}

double ParticleCatalogue::max_radius() const noexcept {
    double r = 0.0;
    for (std::size_t s = 0; s < m_bodies.size(); ++s) {
        r = m_known[s] != 0 ? std::max(r, m_bodies[s].radius) : r;
    }
    return r;
}

void ParticleCatalogue::assign(const ParticleState& p) {
    assign(p.id, p.species, p.radius, p.mass, p.inv_mass, p.inv_inertia);
}

void ParticleCatalogue::assign(std::span<const std::uint32_t> id_of,
                               std::span<const std::uint8_t> species_of,
                               std::span<const double> radius, std::span<const double> mass,
                               std::span<const double> inv_mass,
                               std::span<const double> inv_inertia) {
    const std::size_t n = id_of.size();
    if (species_of.size() != n || radius.size() != n || mass.size() != n || inv_mass.size() != n ||
        inv_inertia.size() != n) {
        throw InternalError("a particle catalogue from arrays of different lengths");
    }
    std::vector<std::uint8_t> species(n, 0);
    std::vector<Body> bodies;
    std::vector<std::uint8_t> known;
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t id = id_of[i];
        if (id >= n) {
            throw SchemaMismatch(fmt::format("particle_id {} out of range (0 to {})", id, n - 1));
        }
        const std::uint8_t s = species_of[i];
        const Body body{radius[i], mass[i], inv_mass[i], inv_inertia[i]};
        if (s >= bodies.size()) {
            bodies.resize(s + 1U);
            known.resize(s + 1U, 0);
        }
        if (known[s] != 0 && !same(bodies[s], body)) {
            throw SchemaMismatch(fmt::format(
                "checkpoint arrays particle_radius, particle_mass, particle_inv_mass, "
                "particle_inv_inertia: particle id {} of species {} differs from the species' "
                "other particles (one body a species is expected)",
                id, s));
        }
        bodies[s] = body;
        known[s] = 1;
        species[id] = s;
    }
    m_species = std::move(species);
    m_bodies = std::move(bodies);
    m_known = std::move(known);
}

} // namespace drumbeat::sim
