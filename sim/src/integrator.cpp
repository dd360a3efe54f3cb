#include "drumbeat/sim/integrator.hpp"

#include "hot_clones.hpp"

namespace drumbeat::sim {

void Integrator::reset_forces(ParticleState& p, const Vec3& gravity, int threads) {
    const Vec3 zero = Vec3::Zero();
    const std::size_t n = p.size();
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        p.f[i] = p.mass[i] * gravity;
        p.t[i] = zero;
    }
}

// Local pointers in both passes: through the arrays' owners the compiler reloads every data
// pointer after each store (Eigen's SSE stores may alias anything).
DRUMBEAT_HOT_CLONES
bool Integrator::kick_drift(ParticleState& p, std::size_t begin, std::size_t end, double dt,
                            const Vec3& gravity_in, const Vec3* x_build, double limit2) noexcept {
    const double h = 0.5 * dt;
    Vec3* const x = p.x.data();
    Vec3* const v = p.v.data();
    Vec3* const w = p.w.data();
    Vec3* const f = p.f.data();
    Vec3* const t = p.t.data();
    const double* const mass = p.mass.data();
    const double* const inv_mass = p.inv_mass.data();
    const double* const inv_inertia = p.inv_inertia.data();
    const Vec3 gravity = gravity_in;
    const Vec3 zero = Vec3::Zero();
    bool stale = false;
    for (std::size_t i = begin; i < end; ++i) {
        v[i] += (h * inv_mass[i]) * f[i];
        w[i] += (h * inv_inertia[i]) * t[i];
        x[i] += dt * v[i];
        f[i] = mass[i] * gravity;
        t[i] = zero;
        stale = stale | ((x[i] - x_build[i]).squaredNorm() > limit2);
    }
    return stale;
}

DRUMBEAT_HOT_CLONES
bool Integrator::second_kick(ParticleState& p, const DrumWalls& walls_in, std::size_t begin,
                             std::size_t end, double dt, double& kinetic) noexcept {
    const double h = 0.5 * dt;
    const Vec3* const x = p.x.data();
    Vec3* const v = p.v.data();
    Vec3* const w = p.w.data();
    const Vec3* const f = p.f.data();
    const Vec3* const t = p.t.data();
    const double* const mass = p.mass.data();
    const double* const inv_mass = p.inv_mass.data();
    const double* const inv_inertia = p.inv_inertia.data();
    const double* const radius = p.radius.data();
    const DrumWalls walls = walls_in;
    double sum = 0; // Σ m v² + I ω², halved once at the end
    bool bad = false;
    for (std::size_t i = begin; i < end; ++i) {
        v[i] += (h * inv_mass[i]) * f[i];
        w[i] += (h * inv_inertia[i]) * t[i];
        // I = (2/5) m r² (ParticleState::add), without the division of 1 / inv_inertia.
        const double r2 = radius[i] * radius[i];
        sum += mass[i] * (v[i].squaredNorm() + 0.4 * r2 * w[i].squaredNorm());
        bad = bad | !walls.contains(x[i]);
    }
    kinetic = 0.5 * sum;
    return bad;
}

// The same loops over the owned particles only (the same arithmetic, particle by particle).
namespace {
/// kick_drift's two lines for one particle, without storing them: the position after the next
/// first half kick (s = Δt / 2m) and drift, against its position at the neighbour build.
inline bool next_drift_exceeds(const Vec3& x, const Vec3& v, const Vec3& f, double s, double dt,
                               const Vec3& x_build, double limit2) noexcept {
    const Vec3 v_half = v + s * f;
    const Vec3 x_next = x + dt * v_half;
    return (x_next - x_build).squaredNorm() > limit2;
}
} // namespace

DRUMBEAT_HOT_CLONES
bool Integrator::kick_drift_owned(ParticleState& p, std::span<const std::uint32_t> owned, double dt,
                                  const Vec3& gravity_in, const Vec3* x_build,
                                  double limit2) noexcept {
    const double h = 0.5 * dt;
    Vec3* const x = p.x.data();
    Vec3* const v = p.v.data();
    Vec3* const w = p.w.data();
    Vec3* const f = p.f.data();
    Vec3* const t = p.t.data();
    const double* const mass = p.mass.data();
    const double* const inv_mass = p.inv_mass.data();
    const double* const inv_inertia = p.inv_inertia.data();
    const Vec3 gravity = gravity_in;
    const Vec3 zero = Vec3::Zero();
    bool stale = false;
    for (const std::size_t i : owned) {
        v[i] += (h * inv_mass[i]) * f[i];
        w[i] += (h * inv_inertia[i]) * t[i];
        x[i] += dt * v[i];
        f[i] = mass[i] * gravity;
        t[i] = zero;
        if (x_build != nullptr) {
            stale = stale | ((x[i] - x_build[i]).squaredNorm() > limit2);
        }
    }
    return stale;
}

DRUMBEAT_HOT_CLONES
bool Integrator::second_kick_owned(ParticleState& p, const DrumWalls& walls_in,
                                   std::span<const std::uint32_t> owned, double dt, double& kinetic,
                                   NextDrift* next) noexcept {
    const double h = 0.5 * dt;
    const Vec3* const x = p.x.data();
    Vec3* const v = p.v.data();
    Vec3* const w = p.w.data();
    const Vec3* const f = p.f.data();
    const Vec3* const t = p.t.data();
    const double* const mass = p.mass.data();
    const double* const inv_mass = p.inv_mass.data();
    const double* const inv_inertia = p.inv_inertia.data();
    const double* const radius = p.radius.data();
    const DrumWalls walls = walls_in;
    const Vec3* const x_build = next != nullptr ? next->x_build : nullptr;
    const double limit2 = next != nullptr ? next->limit2 : 0.0;
    double sum = 0;
    bool bad = false;
    bool stale = false;
    for (const std::size_t i : owned) {
        v[i] += (h * inv_mass[i]) * f[i];
        w[i] += (h * inv_inertia[i]) * t[i];
        const double r2 = radius[i] * radius[i];
        sum += mass[i] * (v[i].squaredNorm() + 0.4 * r2 * w[i].squaredNorm());
        bad = bad | !walls.contains(x[i]);
        if (x_build != nullptr) {
            stale = stale |
                    next_drift_exceeds(x[i], v[i], f[i], h * inv_mass[i], dt, x_build[i], limit2);
        }
    }
    kinetic = 0.5 * sum;
    if (next != nullptr) {
        next->stale = stale;
    }
    return bad;
}

DRUMBEAT_HOT_CLONES
bool Integrator::next_drift_stale(const ParticleState& p, std::span<const std::uint32_t> owned,
                                  double dt, const Vec3* x_build, double limit2) noexcept {
    const double h = 0.5 * dt;
    bool stale = false;
    for (const std::size_t i : owned) {
        stale = stale | next_drift_exceeds(p.x[i], p.v[i], p.f[i], h * p.inv_mass[i], dt,
                                           x_build[i], limit2);
    }
    return stale;
}

} // namespace drumbeat::sim
