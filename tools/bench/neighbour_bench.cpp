// neighbour_bench: times NeighbourList::build, spatial_order and DrumFiller::fill at the paper's
// sizes (6 mm abrasive + 12 mm media at equal volume shares, 0.4 m × 0.4 m drum).
// The bed is a settled-bed-like dense configuration: a simple cubic arrangement of 12 mm blocks
// (each block one 12 mm sphere or eight touching 6 mm spheres, solid fraction 0.52, jitter 0.5 %
// of d) filling the drum from the bottom; labels are shuffled first (as after a fill), then
// spatially sorted. Usage: neighbour_bench [repeats]
#include "drumbeat/sim/drum_filler.hpp"
#include "drumbeat/sim/neighbour_list.hpp"
#include "drumbeat/sim/spatial_order.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <random>
#include <vector>

using drumbeat::sim::NeighbourList;
using Eigen::Vector3d;

namespace {

constexpr double kD = 0.4;
constexpr double kL = 0.4;
constexpr double kSmall = 0.006;
constexpr double kLarge = 0.012;

struct Bed {
    std::vector<Vector3d> x;
    std::vector<double> r;
};

double u01(std::mt19937_64& g) {
    return static_cast<double>(g() >> 11) * 0x1.0p-53;
}

Bed dense_bed(std::size_t n_small, std::size_t n_large, std::uint64_t seed) {
    std::mt19937_64 g(seed);
    const double R = 0.5 * kD;
    std::vector<Vector3d> corners; // lower corner of each 12 mm block fully inside the drum
    for (double y = -R; y + kLarge <= R; y += kLarge) {
        for (double x = -R; x + kLarge <= R; x += kLarge) {
            const double fx = std::max(std::abs(x), std::abs(x + kLarge));
            const double fy = std::max(std::abs(y), std::abs(y + kLarge));
            if (std::hypot(fx, fy) > R) {
                continue;
            }
            for (double z = 0.0; z + kLarge <= kL; z += kLarge) {
                corners.emplace_back(x, y, z);
            }
        }
    }
    std::stable_sort(corners.begin(), corners.end(),
                     [](const Vector3d& a, const Vector3d& b) { return a.y() < b.y(); });
    const std::size_t blocks = n_large + (n_small + 7) / 8;
    corners.resize(std::min(blocks, corners.size()));
    std::vector<char> large(corners.size(), 0);
    std::fill(large.begin(), large.begin() + static_cast<std::ptrdiff_t>(n_large), 1);
    std::shuffle(large.begin(), large.end(), g);
    Bed bed;
    auto place = [&](const Vector3d& corner, double ox, double oy, double oz, double d) {
        const double a = 0.005 * d; // jitter amplitude
        const double px = corner.x() + ox + a * (u01(g) - 0.5);
        const double py = corner.y() + oy + a * (u01(g) - 0.5);
        const double pz = corner.z() + oz + a * (u01(g) - 0.5);
        bed.x.emplace_back(px, py, pz);
        bed.r.push_back(0.5 * d);
    };
    std::size_t small_left = n_small;
    for (std::size_t b = 0; b < corners.size(); ++b) {
        if (large[b] != 0) {
            place(corners[b], 0.5 * kLarge, 0.5 * kLarge, 0.5 * kLarge, kLarge);
            continue;
        }
        for (int k = 0; k < 8 && small_left > 0; ++k, --small_left) {
            place(corners[b], kSmall * ((k & 1) + 0.5), kSmall * (((k >> 1) & 1) + 0.5),
                  kSmall * (((k >> 2) & 1) + 0.5), kSmall);
        }
    }
    // Shuffle the labels (no locality), as the filler's insertion order would leave them.
    std::vector<std::uint32_t> perm(bed.x.size());
    for (std::uint32_t k = 0; k < perm.size(); ++k) {
        perm[k] = k;
    }
    std::shuffle(perm.begin(), perm.end(), g);
    return {drumbeat::sim::gather_in_order(bed.x, perm),
            drumbeat::sim::gather_in_order(bed.r, perm)};
}

template <class F>
double best_ms(int repeats, F&& f) {
    double best = 1e300;
    for (int k = 0; k < repeats; ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        f();
        const auto t1 = std::chrono::steady_clock::now();
        best = std::min(best, std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    return best;
}

void bench_bed(std::size_t n_small, std::size_t n_large, int repeats) {
    const Bed bed = dense_bed(n_small, n_large, 42);
    fmt::print("\nDense bed: {} particles ({} × 6 mm + {} × 12 mm), best of {}\n", bed.x.size(),
               n_small, n_large, repeats);
    for (const double skin_frac : {0.1, 0.2, 0.3}) {
        const double skin = skin_frac * kSmall;
        NeighbourList list(skin);
        const double unsorted = best_ms(repeats, [&] { list.build(bed.x, bed.r); });
        const std::size_t n_pairs = list.pairs().size();
        std::vector<std::uint32_t> order;
        const double sort_ms = best_ms(
            repeats, [&] { order = drumbeat::sim::spatial_order(bed.x, 0.5 * (kLarge + skin)); });
        const auto inv = drumbeat::sim::new_index_of_old(order);
        const Bed sorted{drumbeat::sim::gather_in_order(bed.x, order),
                         drumbeat::sim::gather_in_order(bed.r, order)};
        list.apply_permutation(inv);
        list.build(sorted.x, sorted.r);
        const double sorted_ms = best_ms(repeats, [&] { list.build(sorted.x, sorted.r); });
        bool flag = false;
        const double check_ms = best_ms(repeats, [&] { flag = list.needs_rebuild(sorted.x); });
        fmt::print("  skin {:.1f} d_small: {:7} pairs ({:.2f}/particle) build {:6.2f} ms "
                   "unsorted, {:6.2f} ms sorted; spatial_order {:5.2f} ms; needs_rebuild {:.3f} "
                   "ms{}\n",
                   skin_frac, n_pairs, static_cast<double>(n_pairs) / bed.x.size(), unsorted,
                   sorted_ms, sort_ms, check_ms, flag ? " (!)" : "");
    }
    if (bed.x.size() <= 16000) {
        const double skin = 0.2 * kSmall;
        NeighbourList list(skin);
        list.build(bed.x, bed.r);
        std::vector<drumbeat::sim::PairIJ> brute;
        const double brute_ms =
            best_ms(1, [&] { brute = drumbeat::sim::brute_force_pairs(bed.x, bed.r, skin); });
        const bool equal =
            std::equal(brute.begin(), brute.end(), list.pairs().begin(), list.pairs().end());
        fmt::print("  brute force (skin 0.2 d): {:.0f} ms, equal to build(): {}\n", brute_ms,
                   equal ? "yes" : "NO");
    }
}

void bench_fill(double fill_fraction, int repeats) {
    // Paper composition: equal volume shares, packing fraction 0.6.
    const double drum = M_PI * 0.25 * kD * kD * kL;
    const double solid = 0.6 * fill_fraction * drum;
    const auto n_small =
        static_cast<std::size_t>(std::lround(0.5 * solid / (M_PI / 6 * std::pow(kSmall, 3))));
    const auto n_large =
        static_cast<std::size_t>(std::lround(0.5 * solid / (M_PI / 6 * std::pow(kLarge, 3))));
    const drumbeat::sim::DrumFiller filler;
    std::size_t placed = 0;
    double y_max = -1.0;
    try {
        const double ms = best_ms(repeats, [&] {
            const auto out = filler.fill(kD, kL, {kSmall, kLarge}, {n_small, n_large}, 1);
            placed = out.size();
            for (const auto& p : out) {
                y_max = std::max(y_max, p.position.y());
            }
        });
        fmt::print("  F = {:.2f}: {} + {} = {} spheres placed in {:.1f} ms; highest centre y = "
                   "{:+.3f} m (R = {:.2f} m)\n",
                   fill_fraction, n_small, n_large, placed, ms, y_max, 0.5 * kD);
    } catch (const std::exception& e) {
        fmt::print("  F = {:.2f}: {} + {}: {}\n", fill_fraction, n_small, n_large, e.what());
    }
}

} // namespace

int main(int argc, char** argv) {
    const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
    bench_bed(13333, 1667, repeats);
    bench_bed(26666, 3334, repeats);
    fmt::print("\nDrumFiller (0.4 m × 0.4 m drum, 6/12 mm at equal volume, packing 0.6)\n");
    for (const double f : {0.1, 0.2, 0.3, 0.4, 0.5}) {
        bench_fill(f, f <= 0.2 ? repeats : 1);
    }
    return 0;
}
