// drumbeat-sim's warning for several threads on busy cores (sim/app/busy_machine.hpp).
#include "busy_machine.hpp"

#include <catch2/catch.hpp>

using drumbeat::sim::app::busy_machine_warning;

TEST_CASE("several threads on busy cores are warned of, with the wait policy to set", "[unit]") {
    // 2 threads on 2 CPUs: quiet (load 0.3) fits, a second run's two threads (load 2) do not.
    CHECK_FALSE(busy_machine_warning(0.3, 2, 2, nullptr).has_value());
    const auto busy = busy_machine_warning(2.0, 2, 2, nullptr);
    REQUIRE(busy.has_value());
    CHECK_THAT(*busy, Catch::Contains("load average 2.0 on 2 CPUs") &&
                          Catch::Contains("OMP_WAIT_POLICY=passive"));
    // The boundary: load + threads ≤ cpus + 0.5 is quiet enough.
    CHECK_FALSE(busy_machine_warning(0.5, 2, 2, nullptr).has_value());
    CHECK(busy_machine_warning(0.51, 2, 2, nullptr).has_value());
    // Passive waiting (any case) or one thread: nothing to warn of.
    CHECK_FALSE(busy_machine_warning(5.0, 2, 2, "PASSIVE").has_value());
    CHECK_FALSE(busy_machine_warning(5.0, 2, 2, "passive").has_value());
    CHECK(busy_machine_warning(5.0, 2, 2, "active").has_value());
    CHECK_FALSE(busy_machine_warning(5.0, 2, 1, nullptr).has_value());
    // Unreadable figures: nothing.
    CHECK_FALSE(busy_machine_warning(-1.0, 2, 2, nullptr).has_value());
    CHECK_FALSE(busy_machine_warning(5.0, 0, 2, nullptr).has_value());
}
