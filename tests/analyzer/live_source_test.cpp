// Live source vs file replay on the same synthetic run (docs/DESIGN.md §6: identical numbers).
//
// Run: D = 1 m, L = 2 m, species abrasive (0) and media (1); pair 1 = abrasive-media.
// Events: 5000 at times k·4e-4 s (k = 0…4999, so t ∈ [0, 2)), then 7 more at exactly t = 2.0
// (the bye's end_time: outside the half-open whole-run window); positions on a deterministic
// pseudo-random walk inside the drum; energy (k % 13 + 1)·1e-3 J; pair k % 3. Several events
// share one time (blocks of 4 equal times) and the stream's batch cuts fall inside such blocks.
// Frames every 0.25 s from 0 to 2.0 inclusive (the one at 2.0 is outside the window).
// Expected selected energy (pair 1, t < 2) is summed by the test itself from the list.
#include "drumbeat/analyzer/analysis_request.hpp"
#include "drumbeat/analyzer/file_source.hpp"
#include "drumbeat/analyzer/live_source.hpp"
#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/analyzer/particle_groups.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "drumbeat/schema/version.hpp"
#include "drumbeat/schema/wire_decoder.hpp"
#include "drumbeat/schema/wire_encoder.hpp"
#include "run_meta_builder.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <functional>

using namespace drumbeat;
using namespace drumbeat::analyzer;

namespace {

constexpr const char* kRunId = "0123456789abcdef0123456789abcdef";

struct Synthetic {
    schema::RunMeta meta;
    std::vector<schema::CollisionEvent> events;
    std::vector<schema::Frame> frames;
    double end_time = 2.0;
};

Synthetic make_run() {
    Synthetic s;
    const std::size_t n = 40;
    s.meta = test::RunMetaBuilder()
                 .current_schema()
                 .run_id(kRunId)
                 .drum(1.0, 2.0)
                 .speed(0.0)
                 .intervals(0.25, 0.0)
                 .species({{"abrasive", "abrasive", "ore", 0.05, 2700},
                           {"media", "media", "steel", 0.1, 7800}})
                 .particles(n, [](std::size_t p) { return static_cast<std::uint8_t>(p % 2); })
                 .build();
    std::uint64_t state = 12345;
    const auto next = [&state]() {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<double>(state >> 11) / 9007199254740992.0; // [0, 1)
    };
    const auto add = [&](double t, int k) {
        schema::CollisionEvent e{};
        e.time = t;
        e.position[0] = static_cast<float>(next() - 0.5);
        e.position[1] = static_cast<float>(next() - 0.5);
        e.position[2] = static_cast<float>(2.0 * next());
        e.energy_normal = static_cast<float>((k % 13 + 1) * 1e-3);
        e.energy_tangential = static_cast<float>((k % 5) * 1e-4);
        e.pair = static_cast<std::uint8_t>(k % 3);
        s.events.push_back(e);
    };
    for (int k = 0; k < 5000; ++k) {
        add((k / 4) * 1.6e-3, k); // blocks of 4 equal times
    }
    for (int k = 0; k < 7; ++k) {
        add(2.0, k);
    }
    for (int f = 0; f <= 8; ++f) {
        schema::Frame fr;
        fr.time = 0.25 * f;
        for (std::size_t p = 0; p < n; ++p) {
            fr.position.push_back(static_cast<float>(next() - 0.5));
            fr.position.push_back(static_cast<float>(next() - 0.5));
            fr.position.push_back(static_cast<float>(2.0 * next()));
        }
        fr.velocity.assign(fr.position.size(), 0.0f);
        s.frames.push_back(fr);
    }
    return s;
}

/// The stream of the run: hello, events in batches of `batch` (cuts inside equal-time blocks),
/// each frame after the events before it, bye. Encoded and decoded like a real receiver would.
std::vector<schema::DecodedMessage> stream_of(const Synthetic& s, std::size_t batch) {
    schema::WireEncoder enc(schema::RunId::from_hex(kRunId));
    std::vector<schema::WireMessage> wire;
    wire.push_back(enc.hello(s.meta));
    std::size_t next_frame = 0;
    for (std::size_t i = 0; i < s.events.size(); i += batch) {
        schema::EventBatch b;
        const std::size_t end = std::min(s.events.size(), i + batch);
        b.events.assign(s.events.begin() + static_cast<std::ptrdiff_t>(i),
                        s.events.begin() + static_cast<std::ptrdiff_t>(end));
        while (next_frame < s.frames.size() && s.frames[next_frame].time <= b.events.front().time) {
            wire.push_back(enc.frame(s.frames[next_frame++]));
        }
        wire.push_back(enc.events(b));
    }
    while (next_frame < s.frames.size()) {
        wire.push_back(enc.frame(s.frames[next_frame++]));
    }
    schema::StreamTotals totals;
    totals.complete = true;
    totals.end_time = s.end_time;
    totals.events = s.events.size();
    totals.frames = s.frames.size();
    totals.reason = "complete";
    wire.push_back(enc.bye(totals));
    const schema::WireDecoder dec;
    std::vector<schema::DecodedMessage> out;
    for (const auto& m : wire) {
        out.push_back(dec.decode(m));
    }
    return out;
}

std::filesystem::path write_file(const Synthetic& s, const std::string& name) {
    const auto path = test::fresh_temp_dir(name) / "run.h5";
    auto w = schema::RunFileWriter::create(path, s.meta, {1000, 256, {}});
    schema::EventBatch b;
    b.events = s.events;
    w.append_events(b);
    for (const auto& f : s.frames) {
        w.append_frame(f);
    }
    w.close(s.end_time);
    return path;
}

std::vector<GridSpec> test_grids() {
    GridSpec cyl;
    cyl.kind = GridKind::cylindrical;
    cyl.n = 6;
    cyl.axial = 5;
    return {GridSpec{GridKind::cartesian, 10, std::nullopt, 0, 0.0},
            GridSpec{GridKind::cartesian, 20, std::nullopt, 0, 0.0},
            GridSpec{GridKind::cartesian, 37, std::nullopt, 0, 0.0}, cyl};
}

/// Replay through FileSource and the same accumulator; window = the run span when none given.
nlohmann::json replay_json(const std::filesystem::path& path, std::vector<TimeWindow> windows) {
    const FileSource src = FileSource::open(path);
    if (windows.empty()) {
        windows = {src.span()};
    }
    std::vector<Grid> grids;
    for (const auto& g : test_grids()) {
        grids.emplace_back(g, src.meta().drum_diameter, src.meta().drum_length);
    }
    const PairSelection sel(src.meta().pairs, default_pairs(src.meta()));
    RegionAccumulator acc(grids, windows, sel, ParticleGroups(src.meta()));
    src.replay(acc);
    std::vector<RrteResult> results;
    for (std::size_t g = 0; g < grids.size(); ++g) {
        for (std::size_t w = 0; w < windows.size(); ++w) {
            results.push_back(compute_rrte(acc.totals(g, w), grids[g], sel.names(),
                                           acc.particles().counted_total(), RrteOptions{}));
        }
    }
    nlohmann::json j = rrte_results_json(results, src.meta().run_id);
    for (auto& r : j) {
        r["complete"] = src.reader().complete(); // as `drumbeat-analyze rrte` prints it
    }
    return j;
}

LiveSourceOptions live_options(std::vector<TimeWindow> windows = {}) {
    LiveSourceOptions o;
    o.grids = test_grids();
    o.windows = std::move(windows);
    o.every = 0.5;
    return o;
}

} // namespace

TEST_CASE("Live source gives exactly the replay's RRTE JSON on the same log", "[integration]") {
    const Synthetic s = make_run();
    const auto path = write_file(s, "live-vs-replay");
    const nlohmann::json expected = replay_json(path, {});
    for (const std::size_t batch : {1000u, 333u, 4999u}) {
        LiveSource live(live_options());
        for (const auto& m : stream_of(s, batch)) {
            live.feed(m);
        }
        REQUIRE(live.finished());
        const nlohmann::json got = live.result_json();
        CHECK(got == expected); // every number bit for bit
        CHECK(got.dump() == expected.dump());
    }
    // Independent check of one number: selected (pair 1) energy with t < end_time, in double.
    double energy = 0.0;
    std::uint64_t count = 0;
    for (const auto& e : s.events) {
        if (e.pair == 1 && e.time < s.end_time) {
            energy += static_cast<double>(e.energy());
            ++count;
        }
    }
    const auto& first = expected[0];
    CHECK(first["events"].get<std::uint64_t>() + first["outside"]["events"].get<std::uint64_t>() ==
          count);
    CHECK(first["energy"].get<double>() + first["outside"]["energy"].get<double>() ==
          Approx(energy).epsilon(1e-12));
    CHECK(first["window"][0].get<double>() == 0.0);
    CHECK(first["window"][1].get<double>() == 2.0);
    CHECK(first["frames"].get<std::uint64_t>() == 8); // t = 2.0 excluded
}

TEST_CASE("Live source with explicit windows equals replay with the same windows",
          "[integration]") {
    const Synthetic s = make_run();
    const auto path = write_file(s, "live-windows");
    const std::vector<TimeWindow> windows{{0.5, 1.5}, {1.0, 2.0}, {1.9, 2.5}};
    const nlohmann::json expected = replay_json(path, windows);
    LiveSource live(live_options(windows));
    for (const auto& m : stream_of(s, 777)) {
        live.feed(m);
    }
    CHECK(live.result_json() == expected);
}

TEST_CASE("Live source counts gaps, ignores messages before hello and reports progress", "[unit]") {
    const Synthetic s = make_run();
    auto msgs = stream_of(s, 500);
    LiveSource live(live_options());
    std::vector<LiveProgress> reports;
    live.on_progress([&](const LiveProgress& p) { reports.push_back(p); });
    live.feed(msgs[3]); // before hello: ignored
    CHECK_FALSE(live.started());
    for (std::size_t k = 0; k < msgs.size(); ++k) {
        if (k == 5) {
            continue; // lost on the way
        }
        live.feed(msgs[k]);
    }
    CHECK(live.stats().ignored == 1);
    CHECK(live.stats().lost == 1);
    const auto stream = live.stream_json();
    CHECK(stream["lost"] == 1);
    CHECK(stream["complete"] == false);
    // Reports at 0.5, 1.0, 1.5 and 2.0 s of simulated time (the last one from the frame at 2.0).
    REQUIRE(reports.size() == 4);
    for (std::size_t k = 0; k < reports.size(); ++k) {
        CHECK(reports[k].time >= 0.5 * static_cast<double>(k + 1));
        CHECK(reports[k].total_rrte.has_value());
        CHECK(reports[k].si.has_value());
        CHECK(reports[k].lost == 1);
    }
    // Running total = energy / (N_run · elapsed), N_run = 40.
    const auto& r = reports.back();
    CHECK(*r.total_rrte == Approx(r.energy / (40.0 * r.time)).epsilon(1e-12));
}

TEST_CASE("Live source without bye closes the window at the latest time", "[unit]") {
    const Synthetic s = make_run();
    auto msgs = stream_of(s, 1000);
    msgs.pop_back(); // no bye
    LiveSource live(live_options());
    for (const auto& m : msgs) {
        live.feed(m);
    }
    CHECK_FALSE(live.finished());
    live.finish_incomplete();
    const auto j = live.result_json();
    CHECK(j[0]["window"][1].get<double>() == 2.0);
    CHECK(live.stream_json()["bye"] == false);
}

TEST_CASE("Live source refuses what the recorder refuses and is then incomplete", "[unit]") {
    const Synthetic s = make_run();
    auto msgs = stream_of(s, 1000);
    // msgs: hello, then frames and events; replace one events message by a bad one.
    const auto bad_events = [&](const std::function<void(schema::CollisionEvent&)>& spoil) {
        schema::WireEncoder enc(schema::RunId::from_hex(kRunId), 1); // after the hello
        schema::EventBatch b;
        b.events.assign(s.events.begin(), s.events.begin() + 10);
        spoil(b.events[4]);
        return schema::WireDecoder().decode(enc.events(b));
    };
    struct Case {
        const char* name;
        std::function<void(schema::CollisionEvent&)> spoil;
        const char* word;
    };
    const std::vector<Case> cases{
        {"pair 200", [](schema::CollisionEvent& e) { e.pair = 200; }, "pair index 200"},
        {"negative energy", [](schema::CollisionEvent& e) { e.energy_normal = -140.8f; },
         "energy -140.8"},
        {"NaN energy", [](schema::CollisionEvent& e) { e.energy_rolling = std::nanf(""); },
         "energy nan"},
    };
    for (const auto& c : cases) {
        INFO(c.name);
        LiveSource live(live_options());
        live.feed(msgs[0]); // hello
        CHECK_THROWS_WITH(live.feed(bad_events(c.spoil)),
                          Catch::Contains(c.word) && Catch::Contains("record 4"));
        for (std::size_t k = 1; k < msgs.size(); ++k) {
            if (k == 1) {
                continue; // the bad message took sequence 1
            }
            live.feed(msgs[k]);
        }
        REQUIRE(live.finished());
        CHECK(live.stats().refused == 1);
        CHECK_FALSE(live.complete());
        CHECK(live.stream_json()["complete"] == false);
        CHECK(live.stream_json()["refused"] == 1);
        for (const auto& r : live.result_json()) {
            CHECK(r["complete"] == false);
        }
    }
    // The same stream without the bad message is complete.
    LiveSource live(live_options());
    for (const auto& m : msgs) {
        live.feed(m);
    }
    CHECK(live.complete());
    for (const auto& r : live.result_json()) {
        CHECK(r["complete"] == true);
    }
}

TEST_CASE("Live source events before the previous message's are refused", "[unit]") {
    const Synthetic s = make_run();
    const auto msgs = stream_of(s, 1000);
    LiveSource live(live_options());
    std::size_t k = 0;
    for (; k < msgs.size(); ++k) {
        live.feed(msgs[k]);
        if (live.stats().events >= 2000) {
            break;
        }
    }
    // An events message that starts at t = 0 again (a replayed or reordered batch), with the
    // next sequence number so the tracker takes it as in order.
    schema::WireEncoder enc(schema::RunId::from_hex(kRunId), k + 1);
    schema::EventBatch b;
    b.events.assign(s.events.begin(), s.events.begin() + 5);
    CHECK_THROWS_WITH(live.feed(schema::WireDecoder().decode(enc.events(b))),
                      Catch::Contains("before the previous event"));
    CHECK(live.stats().refused == 1);
}

TEST_CASE("Live source without bye is incomplete in every result", "[unit]") {
    const Synthetic s = make_run();
    auto msgs = stream_of(s, 1000);
    msgs.pop_back(); // no bye
    LiveSource live(live_options());
    for (const auto& m : msgs) {
        live.feed(m);
    }
    live.finish_incomplete();
    CHECK_FALSE(live.complete());
    for (const auto& r : live.result_json()) {
        CHECK(r["complete"] == false);
    }
}
