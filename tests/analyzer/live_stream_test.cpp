// Live source behind a real recorder::StreamReceiver (PULL bind, lossless): a PUSH sender on a
// thread streams a synthetic run; the final JSON must equal the same messages fed in memory.
#include "drumbeat/analyzer/live_source.hpp"
#include "drumbeat/recorder/stream_receiver.hpp"
#include "drumbeat/schema/wire_decoder.hpp"
#include "drumbeat/schema/wire_encoder.hpp"
#include "service_test_run.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <thread>
#include <zmq.hpp>

using namespace drumbeat;
using namespace drumbeat::analyzer;

TEST_CASE("Live source over a PUSH/PULL stream equals the in-memory feed", "[integration]") {
    const schema::RunMeta meta = test::service_meta();
    schema::WireEncoder enc(schema::RunId::from_hex(meta.run_id));
    std::vector<schema::WireMessage> wire{enc.hello(meta)};
    for (int k = 0; k < 40; ++k) {
        schema::EventBatch b;
        for (int r = 0; r < 100; ++r) {
            schema::CollisionEvent e{};
            e.time = 0.001 * (k * 100 + r);
            e.position[0] = static_cast<float>(0.4 * std::sin(r));
            e.position[1] = static_cast<float>(0.4 * std::cos(k));
            e.position[2] = static_cast<float>(0.01 * r);
            e.energy_normal = static_cast<float>(1e-3 * (r % 7 + 1));
            e.pair = static_cast<std::uint8_t>(r % 5);
            b.events.push_back(e);
        }
        wire.push_back(enc.events(b));
        if (k % 10 == 0) {
            schema::Frame f;
            f.time = 0.1 * (k / 10);
            f.position.assign(12, 0.1f);
            f.velocity.assign(12, 0.0f);
            wire.push_back(enc.frame(f));
        }
    }
    schema::StreamTotals totals{true, "complete", 4.0, 4000, 4, 0};
    wire.push_back(enc.bye(totals));

    LiveSourceOptions o;
    o.grids = {GridSpec{GridKind::cartesian, 4, std::nullopt, 0, 0.0}};
    o.every = 0.0;
    LiveSource memory(o);
    const schema::WireDecoder dec;
    for (const auto& m : wire) {
        memory.feed(dec.decode(m));
    }

    recorder::StreamReceiver rx({.endpoint = "tcp://127.0.0.1:*"});
    const std::string endpoint = rx.endpoint();
    std::thread sender([&] {
        zmq::context_t ctx;
        zmq::socket_t push(ctx, zmq::socket_type::push);
        push.set(zmq::sockopt::linger, 5000);
        push.connect(endpoint);
        for (const auto& m : wire) {
            for (std::size_t p = 0; p < m.size(); ++p) {
                push.send(zmq::buffer(m[p].data(), m[p].size()),
                          p + 1 < m.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
            }
        }
    });
    LiveSource live(o);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!live.finished() && std::chrono::steady_clock::now() < deadline) {
        if (auto m = rx.receive(std::chrono::milliseconds(200))) {
            live.feed(*m);
        }
    }
    rx.close();
    sender.join();
    REQUIRE(live.finished());
    CHECK(live.stream_json()["complete"] == true);
    CHECK(live.stream_json()["lost"] == 0);
    CHECK(live.result_json() == memory.result_json());
    CHECK(live.result_json()["window"] == nlohmann::json::array({0.0, 4.0}));
}
