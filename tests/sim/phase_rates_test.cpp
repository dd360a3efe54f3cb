// Unit tests of drumbeat-sim's phase accounting (sim/app/phase_rates.hpp): attribution of each
// interval to settling, spin-up or rotation, the step-weighted contact figure, and the report's
// rates computed by hand.
#include "phase_rates.hpp"

#include <catch2/catch.hpp>

using drumbeat::sim::app::PhaseRates;
using Phase = PhaseRates::Phase;

TEST_CASE("PhaseRates: an interval belongs to the phase of the time at its end", "[unit]") {
    CHECK(PhaseRates::rotation_phase(0.0, 0.5) == Phase::spin_up);
    CHECK(PhaseRates::rotation_phase(0.5, 0.5) == Phase::spin_up);
    CHECK(PhaseRates::rotation_phase(0.5000001, 0.5) == Phase::rotation);
    CHECK(PhaseRates::rotation_phase(0.0, 0.0) == Phase::rotation); // no spin-up
    CHECK(PhaseRates::rotation_phase(0.2, -1.0) == Phase::rotation);
}

TEST_CASE("PhaseRates: totals add up and contacts are weighted by steps", "[unit]") {
    PhaseRates r;
    r.add(Phase::spin_up, 100, 0.01, 2.0, 3.0);
    r.add(Phase::spin_up, 300, 0.03, 4.0, 1.0);
    const auto& t = r.totals(Phase::spin_up);
    CHECK(t.steps == 400);
    CHECK(t.simulated == Approx(0.04));
    CHECK(t.wall == Approx(6.0));
    // (100·3 + 300·1) / 400 = 1.5, not the plain mean 2.
    CHECK(t.contacts_per_particle() == Approx(1.5));
    CHECK(r.totals(Phase::rotation).steps == 0);
    CHECK(r.totals(Phase::rotation).contacts_per_particle() == 0.0);
}

TEST_CASE("PhaseRates: the report shows each phase that ran with its rates", "[unit]") {
    PhaseRates r;
    // 1000 particles, 2000 steps in 4 s: 0.5 M particle-steps/s; 2 contacts/particle: 1 M.
    r.add(Phase::settling, 2000, 0.1, 4.0, 2.0);
    r.add(Phase::rotation, 1000, 0.05, 1.0, 0.5); // 1 M particle-steps/s, 0.5 M contact-steps/s
    const std::string text = r.report(1000, "phases ", "       ");
    CHECK(text ==
          "phases settling  0.100 s in 4.0 s wall: 0.5 M particle-steps/s, 2.00 open contacts per "
          "particle (1 M contact-steps/s)\n"
          "       rotation  0.050 s in 1.0 s wall: 1 M particle-steps/s, 0.50 open contacts per "
          "particle (0.5 M contact-steps/s)\n");
}
