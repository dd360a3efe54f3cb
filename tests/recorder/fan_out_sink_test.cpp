#include "drumbeat/recorder/fan_out_sink.hpp"
#include "drumbeat/recorder/memory_sink.hpp"
#include "drumbeat/schema/error.hpp"
#include "run_meta_builder.hpp"

#include <catch2/catch.hpp>

using namespace drumbeat;

namespace {

/// Records calls and fails at end_run, to check that the other sinks still get theirs.
class FailingSink final : public recorder::EventSink {
public:
    void begin_run(const schema::RunMeta&) override {}
    void write_events(const schema::EventBatch&) override {}
    void write_frame(const schema::Frame&) override {}
    void write_ledger(const schema::LedgerRecord&) override {}
    void flush() override {}
    void end_run(const recorder::RunStatus&) override { throw IoError("disk full (test)"); }
};

} // namespace

TEST_CASE("FanOutSink copies every call to every sink and reports end_run errors", "[unit]") {
    recorder::FanOutSink fan;
    auto a = std::make_unique<recorder::MemorySink>();
    auto b = std::make_unique<recorder::MemorySink>();
    const auto* pa = a.get();
    const auto* pb = b.get();
    fan.add(std::make_unique<FailingSink>());
    fan.add(std::move(a));
    fan.add(std::move(b));

    fan.begin_run(test::RunMetaBuilder().run_id("abc").build());
    schema::EventBatch batch;
    batch.events.resize(3);
    batch.events[2].time = 1.5;
    fan.write_events(batch);
    schema::Frame frame;
    frame.time = 1.5;
    fan.write_frame(frame);
    fan.write_ledger(schema::LedgerRecord{});
    recorder::RunStatus status;
    status.events = 3;
    CHECK_THROWS_AS(fan.end_run(status), IoError);

    for (const auto* m : {pa, pb}) {
        CHECK(m->meta().run_id == "abc");
        CHECK(m->events().size() == 3);
        CHECK(m->frames().size() == 1);
        CHECK(m->ledger().size() == 1);
        REQUIRE(m->status().has_value());
        CHECK(m->status()->events == 3);
    }
}
