// write_sample_run PATH — writes a small run file for the h5py / h5dump layout checks
// (tests/scripts/check_h5_layout.py): 2 species, 12 particles, 35,017 events with ids in three
// uneven batches (chunks of 4,096 rows, an index entry every 1,000 rows), 4 frames, 4 ledger rows.
#include "../support/run_meta_builder.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_writer.hpp"

#include <cstdio>
#include <exception>
#include <random>

using namespace drumbeat::schema;

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: write_sample_run PATH\n");
        return 2;
    }
    try {
        constexpr std::uint32_t kParticles = 12;
        const RunMeta meta =
            drumbeat::test::RunMetaBuilder()
                .run_id("5a3c1e")
                .scene_json(R"({"name": "sample", "drum": {"diameter": 0.2, "length": 0.05}})")
                .software_version("")
                .seed(17)
                .intervals(0.05, 0.01)
                .particles(kParticles, [](std::size_t k) -> std::uint8_t { return k < 4 ? 0 : 1; })
                .build();
        auto writer = RunFileWriter::create(argv[1], meta, {4096, 1000, {}});

        std::mt19937 rng(5);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        double t = 0.0;
        std::uint32_t id = 0;
        for (const std::size_t n : {5000u, 17u, 30000u}) {
            EventBatch batch;
            for (std::size_t k = 0; k < n; ++k) {
                CollisionEvent e{};
                t += u(rng) < 0.3f ? 0.0 : 1e-5; // duplicate times on purpose
                e.time = t;
                e.position[0] = 0.1f * (u(rng) - 0.5f);
                e.position[1] = 0.1f * (u(rng) - 0.5f);
                e.position[2] = 0.05f * u(rng);
                e.energy_normal = 1e-6f * u(rng);
                e.energy_tangential = 1e-7f * u(rng);
                e.energy_rolling = 1e-8f * u(rng);
                e.impact_speed = u(rng);
                e.pair = static_cast<std::uint8_t>(u(rng) * 4.99f);
                e.kind = u(rng) < 0.1f ? EventKind::segment : EventKind::closed;
                batch.events.push_back(e);
                batch.ids.push_back({id++ % kParticles, e.pair >= 3 ? kWallId : 1u});
            }
            writer.append_events(batch);
            writer.flush();
        }
        for (int f = 0; f < 4; ++f) {
            Frame frame;
            frame.time = 0.05 * f;
            frame.position.assign(3 * kParticles, 0.01f * static_cast<float>(f));
            frame.velocity.assign(3 * kParticles, -0.1f * static_cast<float>(f));
            writer.append_frame(frame);
            LedgerRecord r{};
            r.time = frame.time;
            r.kinetic = 1e-3 * f;
            r.drive_work = 2e-3 * f;
            writer.append_ledger(r);
        }
        writer.close();
        std::printf("%llu\n", static_cast<unsigned long long>(writer.event_count()));
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "write_sample_run: %s\n", e.what());
        return 1;
    }
}
