#pragma once
// A synthetic run for the query-service tests, values known by construction.
//
// Drum D = 1 m, L = 1 m; species abrasive (0), media (1); pairs: 0 abrasive-abrasive,
// 1 abrasive-media, 2 media-media, 3 abrasive-wall, 4 media-wall. Four particles (0, 1, 0, 1).
// Events (time s, point m, energy J, pair):
//   0.5 (−.25, −.25, .25)  1 J  1     cell (0,0,0) of the 2-grid
//   1.5 ( .25,  .25, .75)  2 J  1     cell (1,1,1)
//   2.5 ( .25, −.25, .25)  4 J  1     cell (1,0,0)
//   3.5 (−.25, −.25, .25)  8 J  0     abrasive-abrasive
//   3.9 (−.25, −.25, .25) 16 J  4     media-wall
// Frames at t = 0, 1, 2, 3, 4 with every particle at (−.25, −.25, .25); end_time 4 s.
// Span [0, 4); abrasive-media: 3 events, 7 J; all pairs: 31 J.
#include "drumbeat/schema/run_file_writer.hpp"
#include "drumbeat/schema/version.hpp"
#include "run_meta_builder.hpp"

#include <filesystem>

namespace drumbeat::test {

inline schema::RunMeta service_meta() {
    return RunMetaBuilder()
        .current_schema()
        .run_id("00112233445566778899aabbccddeeff")
        .drum(1.0, 1.0)
        .speed(0.0)
        .intervals(1.0, 0.0)
        .species(
            {{"abrasive", "abrasive", "ore", 0.05, 2700}, {"media", "media", "steel", 0.1, 7800}})
        .particles({0, 1, 0, 1})
        .build();
}

/// Writes the run above to `path`; `scale` multiplies every energy (to tell versions apart).
inline void write_service_run(const std::filesystem::path& path, float scale = 1.0f) {
    auto w = schema::RunFileWriter::create(path, service_meta());
    struct E {
        double t, x, y, z;
        float e;
        std::uint8_t pair;
    };
    const E list[] = {{0.5, -.25, -.25, .25, 1, 1},
                      {1.5, .25, .25, .75, 2, 1},
                      {2.5, .25, -.25, .25, 4, 1},
                      {3.5, -.25, -.25, .25, 8, 0},
                      {3.9, -.25, -.25, .25, 16, 4}};
    schema::EventBatch b;
    for (const auto& e : list) {
        schema::CollisionEvent ev{};
        ev.time = e.t;
        ev.position[0] = static_cast<float>(e.x);
        ev.position[1] = static_cast<float>(e.y);
        ev.position[2] = static_cast<float>(e.z);
        ev.energy_normal = e.e * scale;
        ev.pair = e.pair;
        b.events.push_back(ev);
    }
    w.append_events(b);
    for (int f = 0; f <= 4; ++f) {
        schema::Frame fr;
        fr.time = f;
        for (int p = 0; p < 4; ++p) {
            fr.position.insert(fr.position.end(), {-0.25f, -0.25f, 0.25f});
        }
        fr.velocity.assign(fr.position.size(), 0.0f);
        w.append_frame(fr);
    }
    w.close(4.0);
}

} // namespace drumbeat::test
