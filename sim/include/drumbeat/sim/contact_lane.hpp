#pragma once
/// @file contact_lane.hpp
/// The two lane types the contact law (contact_model.hpp) is written over: the vector algebra
/// of one contact, as one type per way of evaluating it.
///
///   ScalarLane  one contact, vectors as Vec3 (Eigen): the scalar path (ContactModel::evaluate,
///               the walls, the one-by-one pair loop); width 1.
///   SimdLane    one lane of a batch, vectors as three plain doubles (Lane3): the body of the
///               ContactBatch loop, which GCC evaluates across its eight lanes in SIMD registers
///               (`omp simd`); width 8.
///
/// Both give the same equations. They differ in rounding only: Eigen evaluates a dot product
/// in SSE packets, GCC fuses other pairs of products into FMA, and a scaled unit vector c·x̂ is
/// c·(x·(1/|x|)) in ScalarLane and (c·(1/|x|))·x in SimdLane. Each path's rounding is part of
/// what a run reproduces bit for bit: change a lane's algebra and every trajectory moves.
/// select(c, a, b) is a ? : both lanes can evaluate without a branch (every operand is finite).
#include "drumbeat/sim/vec3.hpp"

#include <cmath>

namespace drumbeat::sim {

/// Three doubles of one SIMD lane (no Eigen: GCC vectorizes plain scalar code across lanes).
struct Lane3 {
    double x = 0;
    double y = 0;
    double z = 0;
};

[[gnu::always_inline]] inline Lane3 operator+(const Lane3& a, const Lane3& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
[[gnu::always_inline]] inline Lane3 operator-(const Lane3& a, const Lane3& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
[[gnu::always_inline]] inline Lane3 operator-(const Lane3& a) {
    return {-a.x, -a.y, -a.z};
}
[[gnu::always_inline]] inline Lane3& operator+=(Lane3& a, const Lane3& b) {
    return a = a + b;
}
[[gnu::always_inline]] inline Lane3& operator-=(Lane3& a, const Lane3& b) {
    return a = a - b;
}
[[gnu::always_inline]] inline Lane3 operator*(double s, const Lane3& a) {
    return {s * a.x, s * a.y, s * a.z};
}
[[gnu::always_inline]] inline Lane3 operator*(const Lane3& a, double s) {
    return {a.x * s, a.y * s, a.z * s};
}

struct ScalarLane {
    using V = Vec3;
    [[gnu::always_inline]] static V zero() { return V::Zero(); }
    [[gnu::always_inline]] static V unit_x() { return V::UnitX(); }
    [[gnu::always_inline]] static double dot(const V& a, const V& b) { return a.dot(b); }
    [[gnu::always_inline]] static double norm2(const V& a) { return a.squaredNorm(); }
    [[gnu::always_inline]] static V cross(const V& a, const V& b) { return a.cross(b); }
    [[gnu::always_inline]] static V select(bool c, const V& a, const V& b) { return c ? a : b; }
    /// a·x + b·y
    [[gnu::always_inline]] static V weighted_sum(double a, const V& x, double b, const V& y) {
        return a * x + b * y;
    }
    /// c·x̂ where `on` and x ≠ 0, else 0.
    [[gnu::always_inline]] static V scaled_unit(bool on, double c, const V& x) {
        const double length = x.norm();
        return on && length > 0.0 ? V(c * (x * (1.0 / length))) : V(V::Zero());
    }
};

struct SimdLane {
    using V = Lane3;
    [[gnu::always_inline]] static V zero() { return {0.0, 0.0, 0.0}; }
    [[gnu::always_inline]] static V unit_x() { return {1.0, 0.0, 0.0}; }
    [[gnu::always_inline]] static double dot(const V& a, const V& b) {
        return a.x * b.x + a.y * b.y + a.z * b.z;
    }
    [[gnu::always_inline]] static double norm2(const V& a) { return dot(a, a); }
    [[gnu::always_inline]] static V cross(const V& a, const V& b) {
        return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    }
    [[gnu::always_inline]] static V select(bool c, const V& a, const V& b) {
        return {c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z};
    }
    /// a·x + b·y, a·x computed first (the product FMA contraction then fuses).
    [[gnu::always_inline]] static V weighted_sum(double a, const V& x, double b, const V& y) {
        const V first = a * x;
        return first + b * y;
    }
    [[gnu::always_inline]] static V scaled_unit(bool on, double c, const V& x) {
        const double length = std::sqrt(norm2(x));
        const bool unit = on & (length > 0.0);
        const double free = c * (1.0 / (unit ? length : 1.0));
        return (unit ? free : 0.0) * x;
    }
};

} // namespace drumbeat::sim
