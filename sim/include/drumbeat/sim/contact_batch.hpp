#pragma once
/// @file contact_batch.hpp
/// The contact law (contact_model.hpp) for particle pairs, kLanes contacts at a time in
/// structure-of-arrays form: the loop over the lanes evaluates ContactModel::law<SimdLane>
/// (contact_lane.hpp), which the compiler vectorizes (`omp simd`, four doubles per AVX2
/// register). The same equations, units and energy account as one contact, every rolling model,
/// for the pair case only: body 2 is a particle (no work_on_2). The law is branch-free: a lane
/// that does not touch ends with a zero history, as ContactModel::evaluate leaves it.
///
/// Layout: vectors as [component][lane]; the caller fills the inputs and the history of lanes
/// [0, count), calls evaluate(), and reads the outputs and the new history back. Lanes past
/// `count` are computed too (from whatever they hold, finite after construction) and ignored.
/// evaluate() is compiled for AVX2 and for plain x86-64 (hot_clones.hpp) with
/// -fno-trapping-math, without which GCC keeps the selects as branches and the loop scalar.
/// Results agree with ContactModel::evaluate to rounding (the two lane types' order of a dot
/// product, a unit vector's scaling and FMA contraction, contact_lane.hpp);
/// tests/sim/contact_batch_test.cpp checks that.
#include "drumbeat/schema/scene.hpp"
#include "drumbeat/sim/contact_model.hpp"
#include "drumbeat/sim/contact_properties.hpp"

#include <cmath>
#include <cstddef>

namespace drumbeat::sim {

class ContactBatch {
public:
    static constexpr std::size_t kLanes = 8;
    using Lanes = double[kLanes];
    using Lanes3 = double[3][kLanes];

    ContactBatch() { reset(); }

    // Inputs: d = x_2 − x_1 (m), radii (m), velocities (m/s, rad/s), pair properties
    // (contact_properties.hpp).
    alignas(64) Lanes3 d;
    alignas(64) Lanes r_1, r_2;
    alignas(64) Lanes3 v_1, w_1, v_2, w_2;
    alignas(64) Lanes k_hertz, cn_quarter, kt_root, ct_quarter, static_friction,
        rolling_friction, r_star;
    // History in and out (ContactHistory; active as 0 or 1).
    alignas(64) Lanes3 h_tangential, h_normal, h_ft, h_roll_1, h_roll_2;
    alignas(64) Lanes h_fn_elastic, h_fn_damping, h_energy_normal, h_energy_tangential, h_active;
    // Outputs (ContactForce): force on body 2, torques, the unit normal and overlap of this
    // sample, energies over the step (J).
    alignas(64) Lanes3 force, torque_1, torque_2, normal;
    alignas(64) Lanes overlap, approach_speed, elastic_energy, dissipated_normal,
        dissipated_tangential, dissipated_rolling, elastic_residual;

    /// Every lane a separated contact with no history (so unused lanes stay finite).
    void reset();
    /// Lane l's pair properties (contact_properties.hpp).
    void load_properties(std::size_t l, const PairProperties& p) {
        k_hertz[l] = p.k_hertz;
        cn_quarter[l] = p.cn_quarter;
        kt_root[l] = p.kt_root;
        ct_quarter[l] = p.ct_quarter;
        static_friction[l] = p.static_friction;
        rolling_friction[l] = p.rolling_friction;
        r_star[l] = p.r_star;
    }
    /// Lane l's history from / to a contact record.
    void load_history(std::size_t l, const ContactHistory& h);
    void store_history(std::size_t l, ContactHistory& h) const;

    /// Evaluates all lanes over a step dt (s).
    void evaluate(schema::RollingModel rolling, bool clamp_tension, double dt) noexcept;

private:
    template <RollingForm kForm>
    void evaluate_lanes(ContactModel::Switches s, double dt) noexcept;
    template <RollingForm kForm>
    void evaluate_lane(std::size_t l, ContactModel::Switches s, double dt) noexcept;
};

inline void ContactBatch::load_history(std::size_t l, const ContactHistory& h) {
    for (int c = 0; c < 3; ++c) {
        h_tangential[c][l] = h.tangential[c];
        h_normal[c][l] = h.normal[c];
        h_ft[c][l] = h.ft[c];
        h_roll_1[c][l] = h.roll_1[c];
        h_roll_2[c][l] = h.roll_2[c];
    }
    h_fn_elastic[l] = h.fn_elastic;
    h_fn_damping[l] = h.fn_damping;
    h_energy_normal[l] = h.energy_normal;
    h_energy_tangential[l] = h.energy_tangential;
    h_active[l] = h.active ? 1.0 : 0.0;
}

inline void ContactBatch::store_history(std::size_t l, ContactHistory& h) const {
    for (int c = 0; c < 3; ++c) {
        h.tangential[c] = h_tangential[c][l];
        h.normal[c] = h_normal[c][l];
        h.ft[c] = h_ft[c][l];
        h.roll_1[c] = h_roll_1[c][l];
        h.roll_2[c] = h_roll_2[c][l];
    }
    h.fn_elastic = h_fn_elastic[l];
    h.fn_damping = h_fn_damping[l];
    h.energy_normal = h_energy_normal[l];
    h.energy_tangential = h_energy_tangential[l];
    h.active = h_active[l] != 0.0;
}

} // namespace drumbeat::sim
