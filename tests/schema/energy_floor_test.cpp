// negative_energy_floor (energy_floor.hpp): how negative a dissipated energy may be before a
// reader calls the run corrupt (the reader side: run_file_errors_test.cpp).
#include "drumbeat/schema/energy_floor.hpp"
#include "drumbeat/schema/run_meta.hpp"
#include "run_meta_builder.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>

using drumbeat::schema::energy_floors;
using drumbeat::schema::RunMeta;
using drumbeat::schema::SpeciesInfo;

namespace {

RunMeta two_species(double drum_speed, double drum_diameter) {
    return drumbeat::test::RunMetaBuilder()
        .drum(drum_diameter, 0.1)
        .speed(drum_speed)
        .species({{"ore", "abrasive", "ore", 0.006, 2700}, {"ball", "media", "steel", 0.012, 7800}})
        .build();
}

} // namespace

TEST_CASE("energy floors: the heaviest particle's energy at the reference speed, for totals and parts",
          "[unit]") {
    // 12 mm steel: m = 7800 π 0.012³ / 6 = 7.0573e-3 kg. At 40 rpm in a 0.3 m drum ωD/2 =
    // 0.628 m/s, below the 1 m/s floor: E_ref = ½ m = 3.5287e-3 J.
    const double rpm40 = 40.0 * 2.0 * std::numbers::pi / 60.0;
    const auto paper = energy_floors(two_species(rpm40, 0.3));
    CHECK(paper.part == Approx(-3.5287e-3).epsilon(1e-4));
    // Segment totals of real runs reach −5.3e-9 J (energy_floor.hpp): the total's floor is the
    // part's, not a round-off floor.
    CHECK(paper.total == paper.part);
    // At 200 rad/s in a 0.3 m drum ωD/2 = 30 m/s: E_ref = ½ m 900 = 3.1758 J.
    CHECK(energy_floors(two_species(200.0, 0.3)).part == Approx(-3.1758).epsilon(1e-4));
    // The sign of the speed does not matter.
    CHECK(energy_floors(two_species(-200.0, 0.3)).part ==
          energy_floors(two_species(200.0, 0.3)).part);
}

TEST_CASE("energy floors: nothing negative for a run without species or with a NaN speed",
          "[unit]") {
    CHECK(energy_floors(RunMeta{}).total == 0.0);
    CHECK(energy_floors(RunMeta{}).part == 0.0);
    RunMeta m = two_species(1.0, 0.3);
    m.drum_speed = std::numeric_limits<double>::quiet_NaN();
    CHECK(energy_floors(m).total == 0.0);
    CHECK(energy_floors(m).part == 0.0);
}
