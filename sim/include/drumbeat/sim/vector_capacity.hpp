#pragma once
/// @file vector_capacity.hpp
/// The capacity of arrays whose length changes at every neighbour rebuild (a decomposed rank's
/// per-particle arrays: all N particles at a start, then its own and its region's, with a few
/// appended and dropped at each rebuild, docs/MPI.md "Arrays"). std::vector keeps the capacity
/// it once had and doubles it when an append overflows it; these keep a rank's memory at
/// about its arrays' length.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace drumbeat::sim {

/// The spare capacity released when it is more than a quarter of the length (and 64 elements).
template <class T>
void release_spare(std::vector<T>& v) {
    if (v.capacity() > v.size() + v.size() / 4 + 64) {
        v.shrink_to_fit();
    }
}

/// Room for `more` elements, and an eighth of the length beyond them, when the capacity lacks
/// it (instead of the doubling of an overflowing append).
template <class T>
void reserve_more(std::vector<T>& v, std::size_t more) {
    if (v.size() + more > v.capacity()) {
        v.reserve(v.size() + more + v.size() / 8);
    }
}

/// A scratch array of a reordering, released when its capacity is more than a quarter above
/// `length` (the next reordering allocates it at the new length).
template <class T>
void release_scratch(std::vector<T>& v, std::size_t length) {
    if (v.capacity() > length + length / 4 + 64) {
        std::vector<T>().swap(v);
    }
}

/// v[k] = v[order[k]] for each k, in place, then cut to order.size(): order ascending (so
/// order[k] ≥ k, and no row is read after it is overwritten).
template <class T>
void keep_rows(std::vector<T>& v, std::span<const std::uint32_t> order) {
    for (std::size_t k = 0; k < order.size(); ++k) {
        v[k] = v[order[k]];
    }
    v.resize(order.size());
}

} // namespace drumbeat::sim
