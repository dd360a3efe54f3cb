// Neighbour list and spatial order against independent O(N²) oracles (docs/DESIGN.md §4
// "Neighbours").
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/neighbour_list.hpp"
#include "drumbeat/sim/spatial_order.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <span>
#include <vector>

using drumbeat::sim::brute_force_pairs;
using drumbeat::sim::NeighbourList;
using drumbeat::sim::PairIJ;
using Eigen::Vector3d;

namespace {

struct Config {
    std::vector<Vector3d> x;
    std::vector<double> r;
};

double u01(std::mt19937_64& g) {
    return static_cast<double>(g() >> 11) * 0x1.0p-53;
}

/// The test's own O(N²) list (written independently of brute_force_pairs, same definition).
std::vector<PairIJ> oracle(const Config& c, double skin) {
    std::vector<PairIJ> out;
    for (std::uint32_t i = 0; i < c.x.size(); ++i) {
        for (std::uint32_t j = i + 1; j < c.x.size(); ++j) {
            const Vector3d d = c.x[j] - c.x[i];
            const double cut = (c.r[i] + c.r[j]) + skin;
            if (d.x() * d.x() + d.y() * d.y() + d.z() * d.z() < cut * cut) {
                out.push_back({i, j});
            }
        }
    }
    return out;
}

Config uniform(std::size_t n, double box, double radius, std::uint64_t seed) {
    std::mt19937_64 g(seed);
    Config c;
    for (std::size_t i = 0; i < n; ++i) {
        c.x.emplace_back(box * u01(g), box * u01(g), box * u01(g));
        c.r.push_back(radius);
    }
    return c;
}

/// Simple cubic lattice of pitch d (touching spheres) with a small jitter: dense, many pairs
/// within a fraction of the skin of the cutoff.
Config dense_lattice(int side, double d, std::uint64_t seed) {
    std::mt19937_64 g(seed);
    Config c;
    for (int k = 0; k < side; ++k) {
        for (int j = 0; j < side; ++j) {
            for (int i = 0; i < side; ++i) {
                const Vector3d jitter(u01(g) - 0.5, u01(g) - 0.5, u01(g) - 0.5);
                c.x.push_back(d * Vector3d(i, j, k) + 0.02 * d * jitter);
                c.r.push_back(0.5 * d);
            }
        }
    }
    return c;
}

Config two_sizes(std::size_t n, std::uint64_t seed) {
    std::mt19937_64 g(seed);
    Config c;
    for (std::size_t i = 0; i < n; ++i) {
        c.x.emplace_back(0.12 * u01(g), 0.08 * u01(g), 0.1 * u01(g));
        c.r.push_back(i % 8 == 0 ? 0.006 : 0.003);
    }
    return c;
}

Config clustered(std::uint64_t seed) {
    std::mt19937_64 g(seed);
    std::normal_distribution<double> normal(0.0, 0.004);
    Config c;
    for (int cl = 0; cl < 6; ++cl) {
        const Vector3d centre(u01(g), u01(g), u01(g));
        for (int k = 0; k < 120; ++k) {
            c.x.push_back(centre + Vector3d(normal(g), normal(g), normal(g)));
            c.r.push_back(k % 5 == 0 ? 0.006 : 0.003);
        }
    }
    return c;
}

std::vector<PairIJ> built(const Config& c, double skin, int threads = 1) {
    NeighbourList list(skin);
    list.set_threads(threads);
    list.build(c.x, c.r);
    return {list.pairs().begin(), list.pairs().end()};
}

} // namespace

TEST_CASE("NeighbourList equals brute force on varied configurations", "[unit]") {
    const double skin = 0.0012; // 0.2 of the 6 mm diameter
    std::vector<std::pair<const char*, Config>> cases = {
        {"uniform", uniform(800, 0.1, 0.003, 1)}, {"dense lattice", dense_lattice(11, 0.006, 2)},
        {"two sizes 6/12 mm", two_sizes(900, 3)}, {"clustered", clustered(4)},
        {"a few", uniform(3, 0.01, 0.003, 5)},    {"zero", Config{}},
        {"one", uniform(1, 0.1, 0.003, 6)},
    };
    Config same = uniform(40, 0.03, 0.003, 7);
    for (std::size_t i = 0; i < 15; ++i) {
        same.x[i] = Vector3d(0.01, 0.02, 0.03); // identical positions
    }
    cases.emplace_back("identical positions", same);
    Config all_same;
    all_same.x.assign(10, Vector3d(1.0, -2.0, 3.0));
    all_same.r.assign(10, 0.003);
    cases.emplace_back("all identical (zero extent)", all_same);
    Config far = uniform(50, 0.05, 0.003, 8);
    far.x.emplace_back(1.0e4, -3.0e3, 2.0e4); // huge, sparse bounding box
    far.r.push_back(0.003);
    cases.emplace_back("one far away", far);

    for (const auto& [name, c] : cases) {
        INFO(name);
        const auto expected = oracle(c, skin);
        CHECK(built(c, skin) == expected);
        CHECK(built(c, skin, 2) == expected); // threads scan ranges of i, concatenated in order
        CHECK(built(c, skin, 3) == expected);
        CHECK(brute_force_pairs(c.x, c.r, skin) == expected);
    }
    // The dense lattice must hold all 3·10·11² face neighbours and no diagonal ones.
    CHECK(oracle(cases[1].second, skin).size() == 3U * 10U * 11U * 11U);
}

// A rank's list (docs/MPI.md): only the particles of a region (a slab of z, and a few
// scattered ones) are listed; the pairs must be the oracle's pairs of two region particles.
TEST_CASE("NeighbourList over a region lists the whole list's pairs of its particles", "[unit]") {
    const double skin = 0.0012;
    std::mt19937_64 g(11);
    for (const auto& [name, c] : {std::pair{"uniform", uniform(800, 0.1, 0.003, 1)},
                                  std::pair{"two sizes", two_sizes(900, 3)},
                                  std::pair{"dense lattice", dense_lattice(11, 0.006, 2)}}) {
        INFO(name);
        double z_lo = c.x[0].z();
        double z_hi = c.x[0].z();
        for (const auto& x : c.x) {
            z_lo = std::min(z_lo, x.z());
            z_hi = std::max(z_hi, x.z());
        }
        std::vector<std::uint8_t> region(c.x.size());
        for (std::size_t i = 0; i < c.x.size(); ++i) {
            const double f = (c.x[i].z() - z_lo) / (z_hi - z_lo);
            region[i] = (f > 0.3 && f < 0.6) || u01(g) < 0.05 ? 1 : 0;
        }
        std::vector<PairIJ> expected;
        for (const PairIJ& q : oracle(c, skin)) {
            if (region[q.i] != 0 && region[q.j] != 0) {
                expected.push_back(q);
            }
        }
        REQUIRE(!expected.empty());
        for (const int threads : {1, 2, 3}) {
            NeighbourList list(skin);
            list.set_threads(threads);
            list.build(c.x, c.r, region);
            CHECK(std::vector<PairIJ>(list.pairs().begin(), list.pairs().end()) == expected);
            // The positions of the build are every particle's (the displacement test reads
            // them all).
            CHECK(!list.needs_rebuild(c.x));
        }
        NeighbourList none(skin);
        none.build(c.x, c.r, std::vector<std::uint8_t>(c.x.size(), 0));
        CHECK(none.pairs().empty());
        NeighbourList all(skin);
        all.build(c.x, c.r, std::vector<std::uint8_t>(c.x.size(), 1));
        CHECK(std::vector<PairIJ>(all.pairs().begin(), all.pairs().end()) == oracle(c, skin));
        NeighbourList bad(skin);
        CHECK_THROWS_AS(bad.build(c.x, c.r, std::vector<std::uint8_t>(3, 1)),
                        drumbeat::InternalError);
    }
}

TEST_CASE("NeighbourList after a selection lists the kept particles' pairs and carries them",
          "[unit]") {
    const double skin = 0.0012;
    const Config c = two_sizes(900, 3);
    const std::size_t n = c.x.size();
    double z_lo = c.x[0].z();
    double z_hi = c.x[0].z();
    for (const auto& x : c.x) {
        z_lo = std::min(z_lo, x.z());
        z_hi = std::max(z_hi, x.z());
    }
    std::vector<std::uint8_t> region(n);
    std::vector<std::uint32_t> relabel(n, NeighbourList::kDropped);
    Config kept;
    for (std::size_t i = 0; i < n; ++i) {
        const double f = (c.x[i].z() - z_lo) / (z_hi - z_lo);
        region[i] = f > 0.2 && f < 0.7 ? 1 : 0;
        if (region[i] != 0) {
            relabel[i] = static_cast<std::uint32_t>(kept.x.size());
            kept.x.push_back(c.x[i]);
            kept.r.push_back(c.r[i]);
        }
    }
    NeighbourList list(skin);
    list.build(c.x, c.r, region);
    list.apply_selection(relabel, kept.x.size());
    const auto before = oracle(kept, skin); // the kept particles' own list, in their labels
    REQUIRE(before.size() > 100);
    CHECK(std::vector<PairIJ>(list.pairs().begin(), list.pairs().end()) == before);
    CHECK(list.built_for(kept.x.size()));
    CHECK(!list.needs_rebuild(kept.x));
    // Two particles appended (touching particle 0), then a build: the kept pairs carry over.
    for (int k = 0; k < 2; ++k) {
        kept.x.push_back(kept.x[0] + Vector3d(0, 0, (k == 0 ? 1 : -1) * 2.0 * kept.r[0]));
        kept.r.push_back(kept.r[0]);
    }
    list.append_build_positions(std::span<const Vector3d>(kept.x).last(2));
    CHECK(list.built_for(kept.x.size()));
    list.build(kept.x, kept.r);
    const auto after = oracle(kept, skin);
    REQUIRE(std::vector<PairIJ>(list.pairs().begin(), list.pairs().end()) == after);
    std::size_t carried = 0;
    for (std::size_t k = 0; k < after.size(); ++k) {
        const auto at = std::lower_bound(before.begin(), before.end(), after[k]);
        const std::int32_t want = at != before.end() && *at == after[k]
                                      ? static_cast<std::int32_t>(at - before.begin())
                                      : -1;
        CHECK(list.previous_index()[k] == want);
        carried += want >= 0 ? 1 : 0;
    }
    CHECK(carried == before.size());
    // A selection that drops a particle of a listed pair is refused.
    std::vector<std::uint32_t> shift(kept.x.size());
    for (std::size_t i = 0; i < shift.size(); ++i) {
        shift[i] = i == 0 ? NeighbourList::kDropped : static_cast<std::uint32_t>(i - 1);
    }
    CHECK_THROWS_AS(list.apply_selection(shift, shift.size() - 1), drumbeat::InternalError);
}

TEST_CASE("needs_rebuild triggers at a displacement of skin/2", "[unit]") {
    const double skin = 0.001;
    Config c = two_sizes(600, 11);
    NeighbourList list(skin);
    CHECK(list.needs_rebuild(c.x)); // before the first build
    list.build(c.x, c.r);
    CHECK(list.builds() == 1);
    CHECK_FALSE(list.needs_rebuild(c.x));

    std::mt19937_64 g(12);
    std::vector<Vector3d> moved = c.x;
    for (auto& p : moved) { // random directions, lengths up to 0.99 · skin/2
        const Vector3d dir = Vector3d(u01(g) - 0.5, u01(g) - 0.5, u01(g) - 0.5).normalized();
        p += 0.99 * 0.5 * skin * u01(g) * dir;
    }
    CHECK_FALSE(list.needs_rebuild(moved));
    // The list is still valid: every pair in contact at the moved positions is listed.
    {
        Config now{moved, c.r};
        const auto touching = oracle(now, 0.0);
        const auto listed = list.pairs();
        for (const PairIJ& p : touching) {
            CHECK(std::binary_search(listed.begin(), listed.end(), p));
        }
    }
    moved[417] = c.x[417] + Vector3d(0.0, 0.0, 0.51 * skin); // one particle beyond skin/2
    CHECK(list.needs_rebuild(moved));
    moved.pop_back();
    CHECK(list.needs_rebuild(moved)); // the particle count changed
}

TEST_CASE("previous_index maps each pair to the previous build", "[unit]") {
    const double skin = 0.0012;
    Config c = two_sizes(700, 21);
    NeighbourList list(skin);
    list.build(c.x, c.r);
    REQUIRE(list.previous_index().size() == list.pairs().size());
    CHECK(std::all_of(list.previous_index().begin(), list.previous_index().end(),
                      [](std::int32_t v) { return v == -1; }));
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::int32_t> before;
    for (std::size_t k = 0; k < list.pairs().size(); ++k) {
        before[{list.pairs()[k].i, list.pairs()[k].j}] = static_cast<std::int32_t>(k);
    }
    std::mt19937_64 g(22);
    for (auto& p : c.x) { // large moves: many pairs appear and disappear
        p += 0.004 * Vector3d(u01(g) - 0.5, u01(g) - 0.5, u01(g) - 0.5);
    }
    list.build(c.x, c.r);
    CHECK(list.builds() == 2);
    REQUIRE(list.previous_index().size() == list.pairs().size());
    std::size_t kept = 0;
    for (std::size_t k = 0; k < list.pairs().size(); ++k) {
        const auto it = before.find({list.pairs()[k].i, list.pairs()[k].j});
        const std::int32_t want = it == before.end() ? -1 : it->second;
        CHECK(list.previous_index()[k] == want);
        kept += want >= 0 ? 1U : 0U;
    }
    CHECK(kept > 0); // both kinds of pair occur
    CHECK(kept < list.pairs().size());
}

TEST_CASE("previous_index survives a spatial re-sort through apply_permutation", "[unit]") {
    const double skin = 0.0012;
    Config c = two_sizes(800, 31);
    NeighbourList list(skin);
    list.build(c.x, c.r);
    const std::vector<PairIJ> old_pairs(list.pairs().begin(), list.pairs().end());

    const auto order = drumbeat::sim::spatial_order(c.x, 0.5 * (0.012 + skin));
    const auto inv = drumbeat::sim::new_index_of_old(order);
    list.apply_permutation(inv);
    // Relabelled in place, same order k, i < j.
    REQUIRE(list.pairs().size() == old_pairs.size());
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::int32_t> history_slot;
    for (std::size_t k = 0; k < old_pairs.size(); ++k) {
        const std::uint32_t a = inv[old_pairs[k].i];
        const std::uint32_t b = inv[old_pairs[k].j];
        CHECK(list.pairs()[k] == PairIJ{std::min(a, b), std::max(a, b)});
        history_slot[{std::min(a, b), std::max(a, b)}] = static_cast<std::int32_t>(k);
    }
    CHECK_FALSE(list.pairs_sorted());
    Config sorted{drumbeat::sim::gather_in_order(c.x, order),
                  drumbeat::sim::gather_in_order(c.r, order)};
    CHECK_FALSE(list.needs_rebuild(sorted.x)); // the build positions were permuted as well
    std::mt19937_64 g(32);
    for (auto& p : sorted.x) {
        p += 0.003 * Vector3d(u01(g) - 0.5, u01(g) - 0.5, u01(g) - 0.5);
    }
    list.build(sorted.x, sorted.r);
    CHECK(std::vector<PairIJ>(list.pairs().begin(), list.pairs().end()) == oracle(sorted, skin));
    std::size_t kept = 0;
    for (std::size_t k = 0; k < list.pairs().size(); ++k) {
        const auto it = history_slot.find({list.pairs()[k].i, list.pairs()[k].j});
        const std::int32_t want = it == history_slot.end() ? -1 : it->second;
        CHECK(list.previous_index()[k] == want);
        kept += want >= 0 ? 1U : 0U;
    }
    CHECK(kept > list.pairs().size() / 4);
    CHECK_THROWS_AS(list.apply_permutation(std::vector<std::uint32_t>(5, 0)),
                    drumbeat::InternalError);
}

TEST_CASE("spatial_order is a stable permutation that improves locality", "[unit]") {
    Config c = uniform(3000, 0.1, 0.003, 41); // random labels: no locality
    const double skin = 0.0012;
    const auto order = drumbeat::sim::spatial_order(c.x, 0.5 * (0.006 + skin));
    std::vector<std::uint32_t> check = order;
    std::sort(check.begin(), check.end());
    for (std::uint32_t k = 0; k < check.size(); ++k) {
        REQUIRE(check[k] == k);
    }
    auto mean_gap = [&](const Config& cc) {
        const auto pairs = oracle(cc, skin);
        double sum = 0.0;
        for (const auto& p : pairs) {
            sum += static_cast<double>(p.j - p.i);
        }
        return sum / static_cast<double>(pairs.size());
    };
    const Config sorted{drumbeat::sim::gather_in_order(c.x, order),
                        drumbeat::sim::gather_in_order(c.r, order)};
    const double before = mean_gap(c);
    const double after = mean_gap(sorted);
    INFO("mean |i - j| before " << before << ", after " << after);
    CHECK(after < 0.2 * before); // ~1000 before (random), a few tens after

    // Ties (identical positions) keep their old relative order.
    Config ties;
    ties.x = {Vector3d(1, 1, 1), Vector3d(0, 0, 0), Vector3d(1, 1, 1), Vector3d(0, 0, 0)};
    CHECK(drumbeat::sim::spatial_order(ties.x, 0.1) == std::vector<std::uint32_t>{1, 3, 0, 2});
    CHECK(drumbeat::sim::spatial_order({}, 0.1).empty());
    CHECK_THROWS_AS(drumbeat::sim::spatial_order(ties.x, 0.0), drumbeat::InternalError);
    CHECK(drumbeat::sim::new_index_of_old(std::vector<std::uint32_t>{2, 0, 1}) ==
          std::vector<std::uint32_t>{1, 2, 0});
    CHECK_THROWS_AS(drumbeat::sim::new_index_of_old(std::vector<std::uint32_t>{0, 0, 1}),
                    drumbeat::InternalError);
}

TEST_CASE("NeighbourList rejects bad input", "[unit]") {
    CHECK_THROWS_AS(NeighbourList(0.0), drumbeat::ConfigError);
    CHECK_THROWS_AS(NeighbourList(-1e-3), drumbeat::ConfigError);
    CHECK_THROWS_AS(NeighbourList(std::nan("")), drumbeat::ConfigError);
    NeighbourList list(1e-3);
    CHECK(list.skin() == 1e-3);
    std::vector<Vector3d> x = {Vector3d::Zero(), Vector3d::Ones()};
    std::vector<double> r = {0.003};
    CHECK_THROWS_AS(list.build(x, r), drumbeat::InternalError);
    r.push_back(0.003);
    x[1].x() = std::nan("");
    CHECK_THROWS_AS(list.build(x, r), drumbeat::InternalError);
    CHECK(list.builds() == 0);
}
