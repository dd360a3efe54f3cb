// Repeated-query latency of the query service on a 10 M-event run (the target: a repeated
// query on another grid or window answers in < 1 s). Hidden ([.slow]): writes a ~300 MB file.
//   drumbeat_analyzer_tests "[.slow]" -c "Service repeated-query latency"
#include "drumbeat/analyzer/query_service.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "drumbeat/schema/version.hpp"
#include "run_meta_builder.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <chrono>
#include <iostream>
#include <random>

using namespace drumbeat;
using namespace drumbeat::analyzer;
using nlohmann::json;

TEST_CASE("Service repeated-query latency on 10 M events", "[.slow]") {
    const auto dir = test::fresh_temp_dir("service-bench");
    const std::size_t particles = 2000;
    const schema::RunMeta m =
        test::RunMetaBuilder()
            .current_schema()
            .run_id("ffeeddccbbaa99887766554433221100")
            .drum(0.3, 0.1)
            .species({{"abrasive", "abrasive", "ore", 0.004, 2700},
                      {"media", "media", "steel", 0.008, 7800}})
            .particles(particles, [](std::size_t p) { return static_cast<std::uint8_t>(p % 2); })
            .build();
    const std::size_t n_events = 10'000'000;
    const double duration = 10.0;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<float> u(-0.15f, 0.15f);
    std::uniform_real_distribution<float> uz(0.0f, 0.1f);
    {
        auto w = schema::RunFileWriter::create(dir / "big.h5", m);
        schema::EventBatch b;
        std::size_t next_frame = 0;
        for (std::size_t k = 0; k < n_events; k += 100'000) {
            b.clear();
            for (std::size_t r = k; r < k + 100'000; ++r) {
                schema::CollisionEvent e{};
                e.time = duration * static_cast<double>(r) / static_cast<double>(n_events);
                e.position[0] = u(rng);
                e.position[1] = u(rng);
                e.position[2] = uz(rng);
                e.energy_normal = 1e-6f;
                e.pair = static_cast<std::uint8_t>(r % 3);
                b.events.push_back(e);
            }
            w.append_events(b);
            while (static_cast<double>(next_frame) * 0.1 <= b.events.back().time) {
                schema::Frame f;
                f.time = static_cast<double>(next_frame++) * 0.1;
                for (std::size_t p = 0; p < particles; ++p) {
                    f.position.insert(f.position.end(), {u(rng), u(rng), uz(rng)});
                }
                f.velocity.assign(f.position.size(), 0.0f);
                w.append_frame(f);
            }
        }
        w.close(duration);
    }
    QueryServiceOptions o;
    o.data_dir = dir;
    QueryService service(o);
    const auto timed = [&](const json& q) {
        const auto t0 = std::chrono::steady_clock::now();
        const json r = service.handle_json(q.dump());
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        REQUIRE(r["ok"] == true);
        std::cout << "  " << q.dump() << " -> " << s << " s (cache " << r["result"]["cache"] << ", "
                  << r["result"].value("events_scanned", 0) << " events)\n";
        return s;
    };
    std::cout << "Service latency, 10 M events, " << particles << " particles, 101 frames:\n";
    timed({{"op", "rrte"}, {"run", "big.h5"}, {"grid", {20}}, {"window", {{0, 10}}}}); // load
    double worst = 0.0;
    for (const json& q :
         {json{{"op", "rrte"}, {"run", "big.h5"}, {"grid", {10}}, {"window", {{0, 10}}}},
          json{{"op", "rrte"}, {"run", "big.h5"}, {"grid", {37}}, {"window", {{2, 7}}}},
          json{{"op", "rrte"},
               {"run", "big.h5"},
               {"grid", {10, 20, 37}},
               {"window", {{0, 5}, {5, 10}}}},
          json{{"op", "rrte"},
               {"run", "big.h5"},
               {"grid", {"cyl:10x36x5"}},
               {"window", {{0, 10}}}}}) {
        worst = std::max(worst, timed(q));
    }
    std::cout << "  worst repeated query: " << worst << " s\n";
    CHECK(worst < 1.0);
}
