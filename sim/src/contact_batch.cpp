// The batched pair contact model (contact_batch.hpp).
#include "drumbeat/sim/contact_batch.hpp"

#include "hot_clones.hpp"

namespace drumbeat::sim {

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

DRUMBEAT_HOT_CLONES
void ContactBatch::evaluate(schema::RollingModel rolling, bool clamp_tension, double dt) noexcept {
    const bool roll_on = rolling != schema::RollingModel::none;
    // rvd: Ω = ½(ω_1 + ω_2), τ_2 = τ_1; Ai type A: (ω_1 − ω_2), τ_2 = −τ_1. Only the direction
    // of Ω enters (and halving is exact), so the rvd spin is taken as ω_1 + ω_2.
    const double spin_sign = rolling == schema::RollingModel::ai_type_a ? -1.0 : 1.0;
    const double half = 0.5 * dt;
#pragma omp simd
    for (std::size_t l = 0; l < kLanes; ++l) {
        const double dx = d[0][l];
        const double dy = d[1][l];
        const double dz = d[2][l];
        const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
        const bool apart = dist > 0.0;
        const double inv = 1.0 / (apart ? dist : 1.0);
        const double nx = apart ? dx * inv : 1.0;
        const double ny = apart ? dy * inv : 0.0;
        const double nz = apart ? dz * inv : 0.0;
        const double r1 = r_1[l];
        const double r2 = r_2[l];
        const double lap = (r1 + r2) - dist;
        // v_rel = (v_2 − v_1) − (R_1 ω_1 + R_2 ω_2) × n̂
        const double dvx = v_2[0][l] - v_1[0][l];
        const double dvy = v_2[1][l] - v_1[1][l];
        const double dvz = v_2[2][l] - v_1[2][l];
        const double sx = r1 * w_1[0][l] + r2 * w_2[0][l];
        const double sy = r1 * w_1[1][l] + r2 * w_2[1][l];
        const double sz = r1 * w_1[2][l] + r2 * w_2[2][l];
        const double vx = dvx - (sy * nz - sz * ny);
        const double vy = dvy - (sz * nx - sx * nz);
        const double vz = dvz - (sx * ny - sy * nx);
        const double v_n = nx * vx + ny * vy + nz * vz;
        const bool touching = lap > 0.0;
        const double delta = touching ? lap : 0.0;
        const double root = std::sqrt(delta);
        const double quarter = std::sqrt(root);
        // Normal: F_n^e = k_H δ^{3/2}, F_n^d = −c_n v_n (clamped to F_n ≥ 0 on request).
        const double fn_el = k_hertz[l] * delta * root;
        const double fn_d_free = -(cn_quarter[l] * quarter) * v_n;
        const double fn_d_touch = clamp_tension & (fn_el + fn_d_free < 0.0) ? -fn_el : fn_d_free;
        const double fn_d = touching ? fn_d_touch : 0.0;
        const double fn = fn_el + fn_d;
        // Tangential: ξ re-projected, ξ += v_t Δt, spring −S_t ξ capped at μ_s|F_n|.
        const double vtx = vx - v_n * nx;
        const double vty = vy - v_n * ny;
        const double vtz = vz - v_n * nz;
        const double hx = h_tangential[0][l];
        const double hy = h_tangential[1][l];
        const double hz = h_tangential[2][l];
        const double along = hx * nx + hy * ny + hz * nz;
        const double xx = (hx - along * nx) + vtx * dt;
        const double xy = (hy - along * ny) + vty * dt;
        const double xz = (hz - along * nz) + vtz * dt;
        const double s_t = kt_root[l] * root;
        const double c_t = ct_quarter[l] * quarter;
        const double limit = static_friction[l] * std::abs(fn);
        const double spx = -s_t * xx;
        const double spy = -s_t * xy;
        const double spz = -s_t * xz;
        const double spring2 = spx * spx + spy * spy + spz * spz;
        const bool no_grip = !(limit > 0.0) | !touching;
        const bool slide = spring2 > limit * limit;
        const double capped = limit / std::sqrt(slide ? spring2 : 1.0);
        const double shrink = slide ? capped : 1.0;
        const double keep = no_grip ? 0.0 : shrink;
        const double stick_x = spx - c_t * vtx;
        const double stick_y = spy - c_t * vty;
        const double stick_z = spz - c_t * vtz;
        const double slip_x = spx * shrink;
        const double slip_y = spy * shrink;
        const double slip_z = spz * shrink;
        const double ftx = no_grip ? 0.0 : (slide ? slip_x : stick_x);
        const double fty = no_grip ? 0.0 : (slide ? slip_y : stick_y);
        const double ftz = no_grip ? 0.0 : (slide ? slip_z : stick_z);
        const double xix = xx * keep;
        const double xiy = xy * keep;
        const double xiz = xz * keep;
        // Rolling: τ_1 = −μ_r F_n^e R* Ω̂_⊥.
        const double ox = w_1[0][l] + spin_sign * w_2[0][l];
        const double oy = w_1[1][l] + spin_sign * w_2[1][l];
        const double oz = w_1[2][l] + spin_sign * w_2[2][l];
        const double o_n = ox * nx + oy * ny + oz * nz;
        const double px = ox - o_n * nx;
        const double py = oy - o_n * ny;
        const double pz = oz - o_n * nz;
        const double p_norm = std::sqrt(px * px + py * py + pz * pz);
        const double scale = rolling_friction[l] * fn_el;
        const bool rolls = roll_on & (scale > 0.0) & (p_norm > 0.0);
        const double unit_free = -scale * r_star[l] * (1.0 / (rolls ? p_norm : 1.0));
        const double unit = rolls ? unit_free : 0.0;
        const double r1x = unit * px;
        const double r1y = unit * py;
        const double r1z = unit * pz;
        const double r2x = spin_sign * r1x;
        const double r2y = spin_sign * r1y;
        const double r2z = spin_sign * r1z;
        const double u_n = 0.4 * fn_el * delta;
        const double u_t = 0.5 * s_t * (xix * xix + xiy * xiy + xiz * xiz);
        // Force on body 2 and the torques: lever torques −R_k (n̂ × F_t).
        const double fx = fn * nx + ftx;
        const double fy = fn * ny + fty;
        const double fz = fn * nz + ftz;
        const double cx = ny * ftz - nz * fty;
        const double cy = nz * ftx - nx * ftz;
        const double cz = nx * fty - ny * ftx;
        // Trapezoid work of the previous and the new sample over this step.
        const double qx = h_normal[0][l];
        const double qy = h_normal[1][l];
        const double qz = h_normal[2][l];
        const double ux = dvx - (sy * qz - sz * qy);
        const double uy = dvy - (sz * qx - sx * qz);
        const double uz = dvz - (sx * qy - sy * qx);
        const double vn_prev = qx * ux + qy * uy + qz * uz;
        const double w_el = half * (h_fn_elastic[l] * vn_prev + fn_el * v_n);
        const double w_damp = half * (h_fn_damping[l] * vn_prev + fn_d * v_n);
        const double w_t = half * ((h_ft[0][l] * ux + h_ft[1][l] * uy + h_ft[2][l] * uz) +
                                   (ftx * vx + fty * vy + ftz * vz));
        const double w_roll =
            half * (((h_roll_1[0][l] + r1x) * w_1[0][l] + (h_roll_1[1][l] + r1y) * w_1[1][l] +
                     (h_roll_1[2][l] + r1z) * w_1[2][l]) +
                    ((h_roll_2[0][l] + r2x) * w_2[0][l] + (h_roll_2[1][l] + r2y) * w_2[1][l] +
                     (h_roll_2[2][l] + r2z) * w_2[2][l]));
        force[0][l] = fx;
        force[1][l] = fy;
        force[2][l] = fz;
        torque_1[0][l] = r1x - r1 * cx;
        torque_1[1][l] = r1y - r1 * cy;
        torque_1[2][l] = r1z - r1 * cz;
        torque_2[0][l] = r2x - r2 * cx;
        torque_2[1][l] = r2y - r2 * cy;
        torque_2[2][l] = r2z - r2 * cz;
        normal[0][l] = nx;
        normal[1][l] = ny;
        normal[2][l] = nz;
        overlap[l] = lap;
        approach_speed[l] = -v_n;
        elastic_energy[l] = u_n + u_t;
        dissipated_normal[l] = -w_damp;
        dissipated_tangential[l] = -w_t - (u_t - h_energy_tangential[l]);
        dissipated_rolling[l] = -w_roll;
        elastic_residual[l] = w_el + (u_n - h_energy_normal[l]);
        // The new history (all zero once separated).
        const double on = touching ? 1.0 : 0.0;
        h_tangential[0][l] = xix;
        h_tangential[1][l] = xiy;
        h_tangential[2][l] = xiz;
        h_normal[0][l] = on * nx;
        h_normal[1][l] = on * ny;
        h_normal[2][l] = on * nz;
        h_ft[0][l] = ftx;
        h_ft[1][l] = fty;
        h_ft[2][l] = ftz;
        h_roll_1[0][l] = r1x;
        h_roll_1[1][l] = r1y;
        h_roll_1[2][l] = r1z;
        h_roll_2[0][l] = r2x;
        h_roll_2[1][l] = r2y;
        h_roll_2[2][l] = r2z;
        h_fn_elastic[l] = fn_el;
        h_fn_damping[l] = fn_d;
        h_energy_normal[l] = u_n;
        h_energy_tangential[l] = u_t;
        h_active[l] = on;
    }
}

} // namespace drumbeat::sim
