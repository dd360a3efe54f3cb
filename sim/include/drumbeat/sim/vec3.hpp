#pragma once
/// @file vec3.hpp
/// The engine's 3-vector: Eigen::Vector3d (double precision, not over-aligned).
#include <Eigen/Core>
#include <Eigen/Geometry> // cross()

namespace drumbeat::sim {

using Vec3 = Eigen::Vector3d;

} // namespace drumbeat::sim
