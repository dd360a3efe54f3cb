#include "drumbeat/sim/particle_state.hpp"

#include "drumbeat/sim/thread_range.hpp"
#include "drumbeat/sim/vector_capacity.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <omp.h>

namespace drumbeat::sim {

std::uint32_t ParticleState::add(std::uint8_t species_index, double r, double m,
                                 const Vec3& position, const Vec3& velocity, const Vec3& omega) {
    const auto index = static_cast<std::uint32_t>(x.size());
    x.push_back(position);
    v.push_back(velocity);
    w.push_back(omega);
    f.emplace_back(Vec3::Zero());
    t.emplace_back(Vec3::Zero());
    radius.push_back(r);
    mass.push_back(m);
    inv_mass.push_back(1.0 / m);
    inv_inertia.push_back(1.0 / (0.4 * m * r * r));
    species.push_back(species_index);
    id.push_back(index);
    return index;
}

std::uint32_t ParticleState::append(std::uint32_t particle_id, std::uint8_t species_index, double r,
                                    double m, double inverse_mass, double inverse_inertia) {
    const auto index = static_cast<std::uint32_t>(x.size());
    for (std::vector<Vec3>* a : {&x, &v, &w, &f, &t}) {
        a->emplace_back(Vec3::Zero());
    }
    radius.push_back(r);
    mass.push_back(m);
    inv_mass.push_back(inverse_mass);
    inv_inertia.push_back(inverse_inertia);
    species.push_back(species_index);
    id.push_back(particle_id);
    return index;
}

double ParticleState::min_radius() const noexcept {
    double r_min = std::numeric_limits<double>::infinity();
    for (const double r : radius) {
        r_min = std::min(r_min, r);
    }
    return r_min;
}

void ParticleState::permute(std::span<const std::uint32_t> order, int threads) {
    const std::size_t n = size();
    Scratch& s = m_scratch;
    const std::array<std::vector<Vec3>*, 5> vec3 = {&x, &v, &w, &f, &t};
    const std::array<std::vector<double>*, 4> real = {&radius, &mass, &inv_mass, &inv_inertia};
    for (auto& a : s.vec3) {
        a.resize(n);
    }
    for (auto& a : s.real) {
        a.resize(n);
    }
    s.species.resize(n);
    s.id.resize(n);
#pragma omp parallel num_threads(threads) if (threads > 1)
    {
        const auto [k0, k1] = thread_range(n, threads > 1 ? omp_get_thread_num() : 0, threads);
        for (std::size_t a = 0; a < vec3.size(); ++a) {
            gather_range(*vec3[a], order, s.vec3[a], k0, k1);
        }
        for (std::size_t a = 0; a < real.size(); ++a) {
            gather_range(*real[a], order, s.real[a], k0, k1);
        }
        gather_range(species, order, s.species, k0, k1);
        gather_range(id, order, s.id, k0, k1);
    }
    for (std::size_t a = 0; a < vec3.size(); ++a) {
        vec3[a]->swap(s.vec3[a]);
    }
    for (std::size_t a = 0; a < real.size(); ++a) {
        real[a]->swap(s.real[a]);
    }
    species.swap(s.species);
    id.swap(s.id);
}

template <class F>
void ParticleState::for_each_array(F visit) {
    for (std::vector<Vec3>* a : {&x, &v, &w, &f, &t}) {
        visit(*a);
    }
    for (std::vector<double>* a : {&radius, &mass, &inv_mass, &inv_inertia}) {
        visit(*a);
    }
    visit(species);
    visit(id);
}

void ParticleState::keep(std::span<const std::uint32_t> order) {
    for_each_array([order](auto& a) { keep_rows(a, order); });
}

void ParticleState::reserve_more(std::size_t more) {
    for_each_array([more](auto& a) { sim::reserve_more(a, more); });
}

void ParticleState::release_spare() {
    for_each_array([](auto& a) { sim::release_spare(a); });
    const std::size_t n = size();
    Scratch& s = m_scratch;
    for (auto& a : s.vec3) {
        release_scratch(a, n);
    }
    for (auto& a : s.real) {
        release_scratch(a, n);
    }
    release_scratch(s.species, n);
    release_scratch(s.id, n);
}

} // namespace drumbeat::sim
