// Grid cell lookup: expected cells come from the integer cell the test picked (points are built
// from chosen cell indices), never from the code under test.
#include "drumbeat/analyzer/grid.hpp"
#include "drumbeat/schema/error.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>

using namespace drumbeat;
using analyzer::Grid;
using analyzer::GridKind;
using analyzer::GridSpec;

TEST_CASE("Cartesian grid: points at chosen offsets land in their cell for N = 10, 20, 37",
          "[unit]") {
    const double d = 0.5;
    const double l = 0.3;
    for (const int n : {10, 20, 37}) {
        const Grid grid(GridSpec{GridKind::cartesian, n, std::nullopt, 0, 0.0}, d, l);
        // N' = round(L N / D) by integer arithmetic: L/D = 3/5.
        const int nz = (3 * n * 2 + 5) / 10;
        REQUIRE(grid.n_z() == nz);
        REQUIRE(grid.n_i() == n);
        REQUIRE(grid.n_j() == n);
        for (int i = 0; i < n; i += 3) {
            for (int j = n - 1; j >= 0; j -= 4) {
                for (int k = 0; k < nz; k += 5) {
                    for (const double f : {0.05, 0.5, 0.95}) {
                        const double x = -d / 2 + (i + f) * d / n;
                        const double y = -d / 2 + (j + (1.0 - f)) * d / n;
                        const double z = (k + f) * l / nz;
                        const std::int32_t expected = (i * n + j) * nz + k;
                        REQUIRE(grid.cell_of(x, y, z) == expected);
                        REQUIRE(grid.i_of(expected) == i);
                        REQUIRE(grid.j_of(expected) == j);
                        REQUIRE(grid.k_of(expected) == k);
                    }
                }
            }
        }
    }
}

TEST_CASE("Cartesian grid: half-open cells, outer boundary clamps, outside is reported", "[unit]") {
    // D = 2, N = 8: h = 0.25 exactly; L = 1, N' = 4.
    const Grid grid(GridSpec{GridKind::cartesian, 8, std::nullopt, 0, 0.0}, 2.0, 1.0);
    REQUIRE(grid.n_z() == 4);
    for (int i = 0; i < 8; ++i) {
        const double edge = -1.0 + 0.25 * i; // lower edge of cell i belongs to cell i
        CHECK(grid.i_of(grid.cell_of(edge, 0.0, 0.5)) == i);
        CHECK(grid.j_of(grid.cell_of(0.0, edge, 0.5)) == i);
    }
    CHECK(grid.k_of(grid.cell_of(0.0, 0.0, 0.25)) == 1);
    CHECK(grid.cell_of(1.0, 1.0, 1.0) == grid.index(7, 7, 3)); // far boundary clamps
    CHECK(grid.cell_of(-1.0, -1.0, 0.0) == grid.index(0, 0, 0));
    CHECK(grid.cell_of(1.0001, 0.0, 0.5) == Grid::kOutside);
    CHECK(grid.cell_of(0.0, -1.0001, 0.5) == Grid::kOutside);
    CHECK(grid.cell_of(0.0, 0.0, -1e-9) == Grid::kOutside);
    CHECK(grid.cell_of(0.0, 0.0, 1.0 + 1e-9) == Grid::kOutside);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    CHECK(grid.cell_of(nan, 0.0, 0.5) == Grid::kOutside);
    CHECK(grid.cell_of(0.0, 0.0, nan) == Grid::kOutside);
    CHECK(grid.cell_of(1e300, 0.0, 0.5) == Grid::kOutside);

    const Grid tolerant(GridSpec{GridKind::cartesian, 8, std::nullopt, 0, 1e-6}, 2.0, 1.0);
    CHECK(tolerant.cell_of(0.0, 0.0, -1e-9) == tolerant.index(4, 4, 0));
    CHECK(tolerant.cell_of(1.0 + 1e-7, 0.0, 1.0 + 1e-7) == tolerant.index(7, 4, 3));
    CHECK(tolerant.cell_of(1.0 + 1e-5, 0.0, 0.5) == Grid::kOutside);
}

TEST_CASE("Cylindrical grid: points at chosen (r, theta, z) land in their cell", "[unit]") {
    const double d = 0.4;
    const double l = 0.2;
    for (const int n : {5, 10, 20}) {
        const int nt = 12;
        const Grid grid(GridSpec{GridKind::cylindrical, n, 7, nt, 0.0}, d, l);
        REQUIRE(grid.n_i() == n);
        REQUIRE(grid.n_j() == nt);
        REQUIRE(grid.n_z() == 7);
        for (int i = 0; i < n; ++i) {
            for (int j = 0; j < nt; ++j) {
                for (const double f : {0.1, 0.5, 0.9}) {
                    const double r = (i + f) * (d / 2) / n;
                    const double th = (j + f) * 2.0 * std::numbers::pi / nt;
                    const int k = (i + j) % 7;
                    const double z = (k + 0.5) * l / 7;
                    REQUIRE(grid.cell_of(r * std::cos(th), r * std::sin(th), z) ==
                            (i * nt + j) * 7 + k);
                }
            }
        }
        // On the wall (r = R) clamps into the last ring; the box corner is outside the circle.
        CHECK(grid.cell_of(d / 2, 0.0, 0.01) == grid.index(n - 1, 0, 0));
        CHECK(grid.cell_of(0.19, 0.19, 0.01) == Grid::kOutside);
        CHECK(grid.cell_of(0.0, 0.0, l + 0.01) == Grid::kOutside);
    }
    const Grid dflt(GridSpec{GridKind::cylindrical, 6, std::nullopt, 0, 0.0}, 1.0, 1.0);
    CHECK(dflt.n_j() == 24); // default 4 N sectors
}

TEST_CASE("Grid size warning outside 1.5-2 x the media diameter, bad specs throw", "[unit]") {
    // D = 0.5 m, media 12 mm: N = 20 -> 25 mm = 2.08 d; N = 25 -> 20 mm = 1.67 d; N = 30 -> 1.39 d.
    const auto warn = [](int n) {
        return Grid(GridSpec{GridKind::cartesian, n, std::nullopt, 0, 0.0}, 0.5, 0.5)
            .size_warning(0.012);
    };
    CHECK(warn(20).has_value());
    CHECK_FALSE(warn(25).has_value());
    CHECK(warn(30).has_value());
    CHECK_THAT(*warn(20), Catch::Contains("1.5-2"));
    CHECK_THROWS_AS(Grid(GridSpec{GridKind::cartesian, 0, std::nullopt, 0, 0.0}, 0.5, 0.5),
                    ConfigError);
    CHECK_THROWS_AS(Grid(GridSpec{GridKind::cartesian, 10, 0, 0, 0.0}, 0.5, 0.5), ConfigError);
    CHECK_THROWS_AS(Grid(GridSpec{GridKind::cartesian, 10, std::nullopt, 0, 0.0}, 0.0, 0.5),
                    ConfigError);
    CHECK_THROWS_AS(Grid(GridSpec{GridKind::cartesian, 100000, std::nullopt, 0, 0.0}, 0.5, 0.5),
                    ConfigError);
}
