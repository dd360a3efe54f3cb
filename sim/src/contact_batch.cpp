// The batched pair contact model (contact_batch.hpp): the lanes' loop around the one law.
#include "drumbeat/sim/contact_batch.hpp"

#include "hot_clones.hpp"

namespace drumbeat::sim {

namespace {

// One lane's pair properties, named as PairProperties (what ContactModel::law reads).
struct LaneProperties {
    double k_hertz, cn_quarter, kt_root, ct_quarter, static_friction, rolling_friction, r_star;
};

constexpr std::size_t kLanes = ContactBatch::kLanes;

[[gnu::always_inline]] inline Lane3 load(const double* a, std::size_t l) {
    return {a[l], a[kLanes + l], a[2 * kLanes + l]};
}

[[gnu::always_inline]] inline void store(double* a, std::size_t l, const Lane3& v) {
    a[l] = v.x;
    a[kLanes + l] = v.y;
    a[2 * kLanes + l] = v.z;
}

} // namespace

void ContactBatch::reset() {
    for (std::size_t l = 0; l < kLanes; ++l) {
        for (int c = 0; c < 3; ++c) {
            d[c][l] = c == 0 ? 1.0 : 0.0;
            v_1[c][l] = w_1[c][l] = v_2[c][l] = w_2[c][l] = 0;
            h_tangential[c][l] = h_normal[c][l] = h_ft[c][l] = h_roll_1[c][l] = h_roll_2[c][l] = 0;
        }
        r_1[l] = r_2[l] = 0;
        k_hertz[l] = cn_quarter[l] = kt_root[l] = ct_quarter[l] = 0;
        static_friction[l] = rolling_friction[l] = r_star[l] = 0;
        h_fn_elastic[l] = h_fn_damping[l] = h_energy_normal[l] = h_energy_tangential[l] = 0;
        h_active[l] = 0;
    }
}

// One lane. A function of its own, so that its structs are not the loop's locals when the
// `omp simd` loop is lowered (GCC would make each an array by lane in memory, and the loop
// scalar); inlined, they live in registers.
template <RollingForm kForm>
[[gnu::always_inline]] inline void
ContactBatch::evaluate_lane(std::size_t l, ContactModel::Switches s, double dt) noexcept {
    {
        // The geometry from d = x_2 − x_1: n̂ = d/|d| (x̂ for coincident centres), δ = R_1 + R_2 −
        // |d|.
        const Lane3 dd = load(d[0], l);
        const double dist = std::sqrt(SimdLane::norm2(dd));
        const bool apart = dist > 0.0;
        const double inv = 1.0 / (apart ? dist : 1.0);
        BasicContactGeometry<Lane3> g;
        g.normal = SimdLane::select(apart, dd * inv, SimdLane::unit_x());
        g.overlap = (r_1[l] + r_2[l]) - dist;
        g.lever_1 = r_1[l];
        g.lever_2 = r_2[l];
        g.velocity_1 = load(v_1[0], l);
        g.omega_1 = load(w_1[0], l);
        g.velocity_2 = load(v_2[0], l);
        g.omega_2 = load(w_2[0], l);
        const LaneProperties p{k_hertz[l],         cn_quarter[l],       kt_root[l], ct_quarter[l],
                               static_friction[l], rolling_friction[l], r_star[l]};
        BasicContactHistory<Lane3, double> h;
        h.tangential = load(h_tangential[0], l);
        h.normal = load(h_normal[0], l);
        h.fn_elastic = h_fn_elastic[l];
        h.fn_damping = h_fn_damping[l];
        h.ft = load(h_ft[0], l);
        h.roll_1 = load(h_roll_1[0], l);
        h.roll_2 = load(h_roll_2[0], l);
        h.energy_normal = h_energy_normal[l];
        h.energy_tangential = h_energy_tangential[l];
        h.active = h_active[l];
        BasicContactForce<Lane3> f;
        ContactModel::law<SimdLane, kForm, false>(p, g, h, f, dt, s);
        store(force[0], l, f.force);
        store(torque_1[0], l, f.torque_1);
        store(torque_2[0], l, f.torque_2);
        store(normal[0], l, g.normal);
        overlap[l] = g.overlap;
        approach_speed[l] = f.approach_speed;
        elastic_energy[l] = f.elastic_energy;
        dissipated_normal[l] = f.dissipated_normal;
        dissipated_tangential[l] = f.dissipated_tangential;
        dissipated_rolling[l] = f.dissipated_rolling;
        elastic_residual[l] = f.elastic_residual;
        store(h_tangential[0], l, h.tangential);
        store(h_normal[0], l, h.normal);
        h_fn_elastic[l] = h.fn_elastic;
        h_fn_damping[l] = h.fn_damping;
        store(h_ft[0], l, h.ft);
        store(h_roll_1[0], l, h.roll_1);
        store(h_roll_2[0], l, h.roll_2);
        h_energy_normal[l] = h.energy_normal;
        h_energy_tangential[l] = h.energy_tangential;
        h_active[l] = h.active;
    }
}

template <RollingForm kForm>
[[gnu::always_inline]] inline void ContactBatch::evaluate_lanes(ContactModel::Switches s,
                                                                double dt) noexcept {
#pragma omp simd
    for (std::size_t l = 0; l < kLanes; ++l) {
        evaluate_lane<kForm>(l, s, dt);
    }
}

DRUMBEAT_HOT_CLONES
void ContactBatch::evaluate(schema::RollingModel rolling, bool clamp_tension, double dt) noexcept {
    const ContactModel::Switches s{rolling != schema::RollingModel::none,
                                   RollingFriction::spin_sign(rolling, false), false,
                                   clamp_tension};
    if (rolling == schema::RollingModel::constant_torque) {
        evaluate_lanes<RollingForm::constant_torque>(s, dt);
    } else {
        evaluate_lanes<RollingForm::projected>(s, dt);
    }
}

} // namespace drumbeat::sim
