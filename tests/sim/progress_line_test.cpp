// drumbeat-sim's progress line (sim/app/progress_line.hpp): rates and ETA of this process's part.
#include "progress_line.hpp"

#include <catch2/catch.hpp>

using drumbeat::sim::RunProgress;
using drumbeat::sim::app::progress_text;

TEST_CASE("the progress line of a resumed run counts from its checkpoint", "[unit]") {
    // Resumed at t = 20 s (step 2,700,000, 283 M events) towards 30 s: 100 s of wall time later
    // it is at 21 s with 135,000 more steps and 15 M more events. Simulated 1 s per 100 s, so
    // 9 s remain = 900 s; 1,350 steps/s; 150,000 events/s; 15,000 particles → 20.25 M
    // particle-steps/s.
    const RunProgress from{20.0, 30.0, 2'700'000, 283'000'000};
    const RunProgress now{21.0, 30.0, 2'835'000, 298'000'000};
    const std::string line = progress_text(from, now, 100.0, 15'000);
    CHECK(line == "t = 21.000 / 30.000 s  1350 steps/s  20.25 M particle-steps/s  1.5e+05 "
                  "events/s  ETA 900 s");
    // A run from t = 0: 2 s in 10 s of wall, 8 s to go → ETA 40 s.
    const RunProgress start{0.0, 10.0, 0, 0};
    const RunProgress later{2.0, 10.0, 1000, 500};
    CHECK_THAT(progress_text(start, later, 10.0, 10), Catch::Contains("100 steps/s") &&
                                                          Catch::Contains("ETA 40 s") &&
                                                          Catch::Contains("50 events/s"));
    // No wall time yet: no rates, no ETA (no division by zero).
    CHECK_THAT(progress_text(start, start, 0.0, 10), Catch::Contains("ETA 0 s"));
}
