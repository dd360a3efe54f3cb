#include "drumbeat/sim/energy_ledger.hpp"

#include <exception>

namespace drumbeat::sim {

void EnergyLedger::merge(std::span<ForceAccount> accounts, EventCollector& events) {
    std::exception_ptr failure;
    elastic = 0;
    drum_torque = 0;
    for (ForceAccount& a : accounts) {
        if (a.failure && !failure) {
            failure = a.failure;
        }
        dissipated += a.dissipated;
        residual += a.residual;
        elastic += a.elastic;
        drive_work += a.drive_work;
        drum_torque += a.drum_torque;
        for (const PendingEvent& e : a.events) {
            events.push(e.event, e.ids, e.energy);
        }
        a.events.clear();
    }
    if (failure) {
        for (std::size_t t = 1; t < accounts.size(); ++t) {
            accounts[t].own_force.clear();
            accounts[t].own_torque.clear();
        }
        std::rethrow_exception(failure);
    }
}

schema::LedgerRecord EnergyLedger::record(const ParticleState& p, const Vec3& g,
                                          double time) const {
    schema::LedgerRecord r{};
    r.time = time;
    for (std::size_t i = 0; i < p.size(); ++i) {
        r.kinetic += 0.5 * p.mass[i] * p.v[i].squaredNorm();
        r.rotational += 0.5 / p.inv_inertia[i] * p.w[i].squaredNorm();
        r.gravitational -= p.mass[i] * g.dot(p.x[i]);
    }
    contact_sums(r);
    return r;
}

schema::LedgerRecord EnergyLedger::record(std::span<const Vec3> x, std::span<const Vec3> v,
                                          std::span<const Vec3> w,
                                          const ParticleCatalogue& catalogue, const Vec3& g,
                                          double time) const {
    schema::LedgerRecord r{};
    r.time = time;
    for (std::uint32_t id = 0; id < x.size(); ++id) {
        const ParticleCatalogue::Body& b = catalogue.body(id);
        r.kinetic += 0.5 * b.mass * v[id].squaredNorm();
        r.rotational += 0.5 / b.inv_inertia * w[id].squaredNorm();
        r.gravitational -= b.mass * g.dot(x[id]);
    }
    contact_sums(r);
    return r;
}

void EnergyLedger::contact_sums(schema::LedgerRecord& r) const noexcept {
    r.elastic = elastic;
    r.drive_work = drive_work;
    r.dissipated_normal = dissipated.normal;
    r.dissipated_tangential = dissipated.tangential;
    r.dissipated_rolling = dissipated.rolling;
    r.drum_torque = drum_torque;
}

} // namespace drumbeat::sim
