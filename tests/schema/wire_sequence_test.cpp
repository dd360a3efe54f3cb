// Gap counting from sequence numbers (wire_sequence_tracker.hpp), with hand-counted expectations.
#include "drumbeat/schema/wire_sequence_tracker.hpp"

#include <catch2/catch.hpp>

using namespace drumbeat::schema;

namespace {

WireHeader header(const RunId& run, std::uint64_t sequence) {
    WireHeader h;
    h.run_id = run;
    h.sequence = sequence;
    return h;
}

} // namespace

TEST_CASE("Sequence tracker counts lost, duplicate and late messages", "[unit]") {
    const RunId a = RunId::from_hex("11111111111111111111111111111111");
    const RunId b = RunId::from_hex("22222222222222222222222222222222");
    WireSequenceTracker t;
    CHECK_FALSE(t.started());
    CHECK(t.observe(header(a, 0)) == 0);
    CHECK(t.observe(header(a, 1)) == 0);
    CHECK(t.observe(header(a, 4)) == 2); // 2 and 3 lost
    CHECK(t.observe(header(a, 4)) == 0); // duplicate
    CHECK(t.observe(header(a, 3)) == 0); // late
    CHECK(t.observe(header(a, 10)) == 5);
    CHECK(t.received() == 6);
    CHECK(t.lost() == 7);
    CHECK(t.out_of_order() == 2);
    CHECK(t.first_sequence() == 0);
    // A new run id starts over; joining late shows in first_sequence, not in lost.
    CHECK(t.observe(header(b, 30)) == 0);
    CHECK(t.run_id() == b);
    CHECK(t.first_sequence() == 30);
    CHECK(t.lost() == 0);
    CHECK(t.restarts() == 1);
    CHECK(t.observe(header(b, 31)) == 0);
    CHECK(t.received() == 2);
}
