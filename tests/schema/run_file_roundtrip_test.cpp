// Run file round trip: events (several uneven batches crossing chunk and index boundaries, with
// flushes that write partial chunks), windows through the time index, frames, ledger and meta.
// Expected values are the test's own inputs; comparisons are bit for bit (memcmp) unless stated.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "drumbeat/schema/version.hpp"
#include "run_meta_builder.hpp"
#include "test_paths.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstring>
#include <limits>
#include <random>

using namespace drumbeat::schema;

namespace {

RunMeta sample_meta(std::size_t particles) {
    return drumbeat::test::RunMetaBuilder()
        .run_id("0123abcd")
        .scene_json(R"({"name": "round-trip", "drum": {"diameter": 0.3}})")
        .software_version("test-1.2.3")
        .seed(0xFEEDFACECAFEBEEFull)
        .drum(0.3, 0.1)
        .intervals(0.05, 0.01)
        .species({{"media", "media", "steel", 0.01, 7800.0},
                  {"abrasive", "abrasive", "glass", 0.004, 2500.0}})
        .particles(particles, [](std::size_t k) { return static_cast<std::uint8_t>(k % 2); })
        .build();
}

/// Non-decreasing times with many exact duplicates (step 0 with probability 1/3).
std::vector<CollisionEvent> make_events(std::size_t n, std::mt19937_64& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::uniform_int_distribution<int> pair(0, 4);
    std::uniform_int_distribution<int> step(0, 2);
    std::vector<CollisionEvent> events(n);
    double t = 0.5;
    for (auto& e : events) {
        t += step(rng) == 0 ? 0.0 : 1e-3 * u(rng);
        e = CollisionEvent{};
        e.time = t;
        e.position[0] = u(rng) - 0.5f;
        e.position[1] = u(rng) - 0.5f;
        e.position[2] = 0.1f * u(rng);
        e.energy_normal = 1e-6f * u(rng);
        e.energy_tangential = 1e-7f * u(rng);
        e.energy_rolling = 1e-8f * u(rng);
        e.impact_speed = u(rng);
        e.pair = static_cast<std::uint8_t>(pair(rng));
        e.kind = u(rng) < 0.2f ? EventKind::segment : EventKind::closed;
    }
    return events;
}

const std::vector<std::size_t> kBatchSizes = {1, 99, 250, 0, 37, 513, 7, 1000, 64, 3};

struct Written {
    std::filesystem::path path;
    std::vector<CollisionEvent> events;
    std::vector<EventIds> ids;
};

Written write_run(const std::string& name, bool with_ids, RunFileWriterOptions options) {
    Written w;
    w.path = drumbeat::test::fresh_temp_dir(name) / "run.h5";
    std::mt19937_64 rng(42);
    std::size_t total = 0;
    for (auto n : kBatchSizes) {
        total += n;
    }
    w.events = make_events(total, rng);
    for (std::size_t k = 0; k < total; ++k) {
        w.ids.push_back({static_cast<std::uint32_t>(k * 7), k % 5 == 0 ? kWallId : 3u});
    }
    auto writer = RunFileWriter::create(w.path, sample_meta(6), options);
    std::size_t at = 0;
    int batch_no = 0;
    for (auto n : kBatchSizes) {
        EventBatch batch;
        batch.events.assign(w.events.begin() + static_cast<long>(at),
                            w.events.begin() + static_cast<long>(at + n));
        if (with_ids) {
            batch.ids.assign(w.ids.begin() + static_cast<long>(at),
                             w.ids.begin() + static_cast<long>(at + n));
        }
        writer.append_events(batch);
        at += n;
        if (++batch_no % 3 == 0) {
            writer.flush(); // writes a partial chunk that a later full write replaces
        }
    }
    REQUIRE(writer.event_count() == total);
    writer.close();
    if (!with_ids) {
        w.ids.clear();
    }
    return w;
}

void require_same(const std::vector<CollisionEvent>& got, const std::vector<CollisionEvent>& want) {
    REQUIRE(got.size() == want.size());
    if (got.empty() ||
        std::memcmp(got.data(), want.data(), got.size() * sizeof(CollisionEvent)) == 0) {
        return;
    }
    for (std::size_t k = 0; k < got.size(); ++k) { // report the first differing row
        INFO("row " << k << " of " << got.size());
        REQUIRE(std::memcmp(&got[k], &want[k], sizeof(CollisionEvent)) == 0);
    }
}

} // namespace

TEST_CASE("Run file events round trip bit for bit across uneven batches", "[unit]") {
    const bool with_ids = GENERATE(false, true);
    const Written w = write_run(with_ids ? "rt-ids" : "rt", with_ids, {100, 37, {}});
    const auto reader = RunFileReader::open(w.path);
    REQUIRE(reader.complete());
    REQUIRE(reader.event_count() == w.events.size());
    REQUIRE(reader.has_ids() == with_ids);
    REQUIRE(reader.index_stride() == 37);
    REQUIRE(reader.end_time() == w.events.back().time);

    EventBatch all;
    reader.read_events(0, w.events.size(), event_columns::all, all);
    require_same(all.events, w.events);
    if (with_ids) {
        REQUIRE(std::memcmp(all.ids.data(), w.ids.data(), w.ids.size() * sizeof(EventIds)) == 0);
    } else {
        REQUIRE(all.ids.empty());
    }

    // The stored total is en + et + er summed in float by this test, in that order.
    EventBatch analysis;
    reader.read_events(0, w.events.size(), event_columns::analysis, analysis);
    for (std::size_t k = 0; k < w.events.size(); ++k) {
        const CollisionEvent& e = w.events[k];
        const float total = (e.energy_normal + e.energy_tangential) + e.energy_rolling;
        REQUIRE(std::memcmp(&analysis.events[k].energy_normal, &total, sizeof(float)) == 0);
        REQUIRE(analysis.events[k].energy_tangential == 0.0f);
        REQUIRE(analysis.events[k].impact_speed == 0.0f); // not requested
        REQUIRE(analysis.events[k].pair == e.pair);
    }
}

TEST_CASE("Run file windows through the index equal filtering a full read", "[unit]") {
    const Written w = write_run("windows", true, {64, 29, {}});
    const auto reader = RunFileReader::open(w.path);
    std::vector<double> times;
    for (const auto& e : w.events) {
        times.push_back(e.time);
    }
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> span(times.front() - 0.1, times.back() + 0.1);
    std::uniform_int_distribution<std::size_t> pick(0, times.size() - 1);
    const std::size_t batch_choices[] = {13, 64, 100, 257, 5000};
    const double inf = std::numeric_limits<double>::infinity();
    std::size_t non_empty = 0;
    for (int trial = 0; trial < 200; ++trial) {
        double t0 = 0;
        double t1 = 0;
        switch (trial % 5) {
        case 0:
            t0 = span(rng);
            t1 = span(rng);
            break; // random, may be t1 < t0
        case 1:
            t0 = times[pick(rng)];
            t1 = times[pick(rng)];
            break; // exact (duplicate) times
        case 2:
            t0 = -inf;
            t1 = times[pick(rng)];
            break;
        case 3:
            t0 = times[pick(rng)];
            t1 = inf;
            break;
        default: // windows wholly before or after the run, or empty
            t0 = (trial % 2 == 0) ? times.front() - 1.0 : times.back() + 1e-9;
            t1 = (trial % 2 == 0) ? times.front() : times.back() + 1.0;
        }
        // One-row batches are slow (ten reads per row): only in a few trials.
        const std::size_t batch_rows =
            trial % 100 == 1 ? 1 : batch_choices[static_cast<std::size_t>(trial / 5) % 5];
        INFO("window [" << t0 << ", " << t1 << ") batch_rows " << batch_rows);
        std::vector<CollisionEvent> want;
        std::vector<EventIds> want_ids;
        for (std::size_t k = 0; k < w.events.size(); ++k) {
            if (t0 <= w.events[k].time && w.events[k].time < t1) {
                want.push_back(w.events[k]);
                want_ids.push_back(w.ids[k]);
            }
        }
        std::vector<CollisionEvent> got;
        std::vector<EventIds> got_ids;
        const auto n = reader.for_each_batch(t0, t1, batch_rows, [&](const EventBatch& b) {
            REQUIRE(!b.empty());
            REQUIRE(b.size() <= batch_rows);
            got.insert(got.end(), b.events.begin(), b.events.end());
            got_ids.insert(got_ids.end(), b.ids.begin(), b.ids.end());
        });
        REQUIRE(n == want.size());
        require_same(got, want);
        REQUIRE(got_ids.size() == want_ids.size());
        REQUIRE((got_ids.empty() ||
                 std::memcmp(got_ids.data(), want_ids.data(), got_ids.size() * 8) == 0));
        // The column path delivers the same rows: time, position, pair and the stored total.
        std::size_t row = 0;
        const auto nc =
            reader.for_each_column_batch(t0, t1, batch_rows, [&](const EventColumnBatch& b) {
                REQUIRE(!b.empty());
                REQUIRE(b.size() <= batch_rows);
                REQUIRE(b.position.size() == 3 * b.size());
                REQUIRE(b.pair.size() == b.size());
                REQUIRE(b.energy.size() == b.size());
                for (std::size_t k = 0; k < b.size(); ++k, ++row) {
                    REQUIRE(row < want.size());
                    const CollisionEvent& e = want[row];
                    REQUIRE(b.time[k] == e.time);
                    REQUIRE(std::memcmp(&b.position[3 * k], e.position, 3 * sizeof(float)) == 0);
                    REQUIRE(b.pair[k] == e.pair);
                    REQUIRE(b.energy[k] == e.energy());
                }
            });
        REQUIRE(nc == want.size());
        REQUIRE(row == want.size());
        non_empty += want.empty() ? 0 : 1;
        // The seek alone agrees with a binary search of the test's own times.
        const auto lb = std::lower_bound(times.begin(), times.end(), t0) - times.begin();
        REQUIRE(reader.first_row_at_or_after(t0) == static_cast<std::uint64_t>(lb));
    }
    CHECK(non_empty > 70);
}

TEST_CASE("Run file frames, ledger and meta round trip", "[unit]") {
    const auto path = drumbeat::test::fresh_temp_dir("frames") / "run.h5";
    const RunMeta meta = sample_meta(5);
    std::vector<Frame> frames;
    std::vector<LedgerRecord> ledger;
    {
        auto writer = RunFileWriter::create(path, meta);
        for (int f = 0; f < 3; ++f) {
            Frame frame;
            frame.time = 0.05 * f;
            for (int v = 0; v < 15; ++v) {
                frame.position.push_back(0.001f * static_cast<float>(v + 100 * f));
                frame.velocity.push_back(-0.5f * static_cast<float>(v - f));
            }
            writer.append_frame(frame);
            frames.push_back(frame);
            double fields[10];
            for (int c = 0; c < 10; ++c) {
                fields[c] = 1.0 / (1 + c + f); // distinct, non-round values
            }
            fields[0] = frame.time;
            LedgerRecord r{};
            std::memcpy(&r, fields, sizeof(r));
            writer.append_ledger(r);
            ledger.push_back(r);
        }
        writer.close(2.5);
    }
    const auto reader = RunFileReader::open(path);
    REQUIRE(reader.end_time() == 2.5);
    REQUIRE(reader.event_count() == 0);
    REQUIRE(reader.frame_count() == 3);
    REQUIRE(reader.frame_times() == std::vector<double>{0.0, 0.05, 0.1});
    for (std::uint64_t f = 0; f < 3; ++f) {
        const Frame got = reader.read_frame(f);
        REQUIRE(got.time == frames[f].time);
        REQUIRE(got.position == frames[f].position);
        REQUIRE(got.velocity == frames[f].velocity);
    }
    REQUIRE_THROWS_AS(reader.read_frame(3), drumbeat::IoError);
    const auto got_ledger = reader.ledger();
    REQUIRE(got_ledger.size() == ledger.size());
    REQUIRE(std::memcmp(got_ledger.data(), ledger.data(), ledger.size() * sizeof(LedgerRecord)) ==
            0);

    const RunMeta& m = reader.meta();
    CHECK(m.schema_version == kSchemaVersion);
    CHECK(m.run_id == meta.run_id);
    CHECK(m.scene_json == meta.scene_json);
    CHECK(m.software_version == meta.software_version);
    CHECK(m.seed == meta.seed);
    CHECK(m.drum_diameter == meta.drum_diameter);
    CHECK(m.drum_length == meta.drum_length);
    CHECK(m.drum_speed == meta.drum_speed);
    CHECK(m.frame_interval == meta.frame_interval);
    CHECK(m.segment_interval == meta.segment_interval);
    REQUIRE(m.species.size() == 2);
    CHECK(m.species[1].name == "abrasive");
    CHECK(m.species[1].role == "abrasive");
    CHECK(m.species[1].material == "glass");
    CHECK(m.species[1].diameter == 0.004);
    CHECK(m.species[1].density == 2500.0);
    REQUIRE(m.pairs.size() == 5);
    for (std::size_t k = 0; k < 5; ++k) {
        CHECK(m.pairs[k].name == meta.pairs[k].name);
        CHECK(m.pairs[k].first == meta.pairs[k].first);
        CHECK(m.pairs[k].second == meta.pairs[k].second);
    }
    CHECK(m.pairs.index(1, kWallSpecies) == 4); // the rebuilt table still computes indices
    CHECK(m.pairs.find("media-abrasive").value() == 1);
    CHECK(m.particles.species == meta.particles.species);
    CHECK(m.particles.radius == meta.particles.radius);
}

TEST_CASE("A writer destroyed without close leaves a readable, incomplete file", "[unit]") {
    const auto path = drumbeat::test::fresh_temp_dir("abandoned") / "run.h5";
    std::mt19937_64 rng(3);
    EventBatch batch;
    batch.events = make_events(150, rng);
    {
        auto writer = RunFileWriter::create(path, sample_meta(2), {64, 16, {}});
        writer.append_events(batch);
    }
    const auto reader = RunFileReader::open(path);
    CHECK_FALSE(reader.complete());
    EventBatch got;
    reader.read_events(0, reader.event_count(), event_columns::all, got);
    require_same(got.events, batch.events);
}
