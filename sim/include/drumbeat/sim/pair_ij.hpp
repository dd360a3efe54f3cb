#pragma once
/// @file pair_ij.hpp
/// A candidate particle pair of the half neighbour list (i < j), indices into the current
/// (possibly spatially re-sorted) particle arrays.
#include <compare>
#include <cstdint>

namespace drumbeat::sim {

struct PairIJ {
    std::uint32_t i;
    std::uint32_t j;
    friend constexpr auto operator<=>(const PairIJ&, const PairIJ&) = default;
};

} // namespace drumbeat::sim
