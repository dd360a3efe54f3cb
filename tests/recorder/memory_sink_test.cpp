#include "drumbeat/recorder/memory_sink.hpp"
#include "drumbeat/schema/error.hpp"

#include <catch2/catch.hpp>

using namespace drumbeat;

namespace {
schema::CollisionEvent event_at(double t) {
    schema::CollisionEvent e{};
    e.time = t;
    e.energy_normal = 1.0f;
    return e;
}
} // namespace

TEST_CASE("MemorySink keeps batches in order and refuses time going backwards", "[unit]") {
    recorder::MemorySink sink;
    sink.begin_run(schema::RunMeta{});
    schema::EventBatch a;
    a.events = {event_at(0.1), event_at(0.2)};
    sink.write_events(a);
    schema::EventBatch b;
    b.events = {event_at(0.2), event_at(0.3)};
    sink.write_events(b);
    REQUIRE(sink.events().size() == 4);
    CHECK(sink.events().events[3].time == 0.3);

    schema::EventBatch late;
    late.events = {event_at(0.05)};
    CHECK_THROWS_AS(sink.write_events(late), SchemaMismatch);

    schema::EventBatch unordered;
    unordered.events = {event_at(0.5), event_at(0.4)};
    CHECK_THROWS_AS(sink.write_events(unordered), SchemaMismatch);
    CHECK(sink.events().size() == 4);
}
