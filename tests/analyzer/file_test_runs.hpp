#pragma once
/// Synthetic run files with answers known by construction, for the file-source and CLI tests.
///
/// "known" run: drum D = 0.2 m, L = 0.1 m (grid 20: h = h_z = 0.01 m, N' = 10); species media
/// (d 6 mm) and abrasive (d 3 mm); pair table {media-media 0, abrasive-media 1,
/// abrasive-abrasive 2, media-wall 3, abrasive-wall 4}. Six particles fixed at cell centres
/// (grid 20), frames at t = k/10, k = 0…9, end time 1.0 s. Events: 3,000 huge (1e20 J) events
/// in [0, 0.2), the chosen events of `chosen()` evenly spaced in [0.2, 0.6) (the first at 0.2
/// exactly), one huge event at exactly 0.6 and 3,000 huge events in (0.6, 1.0).
#include "drumbeat/schema/run_file_writer.hpp"
#include "run_meta_builder.hpp"

#include <array>
#include <cmath>
#include <filesystem>
#include <vector>

namespace drumbeat::test {

inline constexpr double kD = 0.2;
inline constexpr double kL = 0.1;
inline constexpr double kH = 0.01; ///< cell size of grid 20 across and along z
inline constexpr float kHuge = 1e20f;

struct Cell {
    int i, j, k;
};
/// Centre of cell (i, j, k) of grid 20.
inline std::array<float, 3> centre(Cell c) {
    return {static_cast<float>(-kD / 2 + (c.i + 0.5) * kH),
            static_cast<float>(-kD / 2 + (c.j + 0.5) * kH), static_cast<float>((c.k + 0.5) * kH)};
}

struct Particle {
    std::uint8_t species; ///< 0 media, 1 abrasive
    Cell cell;
};
inline const std::vector<Particle>& particles() {
    static const std::vector<Particle> p{{0, {3, 4, 2}},  {0, {3, 4, 7}},   {1, {10, 10, 5}},
                                         {1, {15, 2, 0}}, {0, {10, 10, 9}}, {1, {10, 11, 5}}};
    return p;
}

struct Chosen {
    Cell cell;
    float energy;
    std::uint8_t pair;
    int count;
};
/// The in-window events: cell, energy (J), pair, how many.
inline const std::vector<Chosen>& chosen() {
    static const std::vector<Chosen> c{{{3, 4, 2}, 1e-3f, 1, 100},
                                       {{10, 10, 5}, 2e-3f, 1, 200},
                                       {{10, 11, 5}, 5e-4f, 1, 50},
                                       {{0, 0, 0}, 7e-4f, 1, 30},
                                       {{3, 4, 7}, 1.0f, 3, 40}};
    return c;
}

inline schema::RunMeta known_meta() {
    std::vector<std::uint8_t> species;
    for (const auto& p : particles()) {
        species.push_back(p.species);
    }
    return RunMetaBuilder()
        .run_id("c0ffee")
        .scene_json(R"({"name": "known-answers"})")
        .drum(kD, kL)
        .speed(4.0)
        .intervals(0.1, 0.01)
        .species({{"media", "media", "steel", 0.006, 7800.0},
                  {"abrasive", "abrasive", "glass", 0.003, 2500.0}})
        .particles(species)
        .build();
}

inline schema::CollisionEvent event_at(double t, std::array<float, 3> x, float e,
                                       std::uint8_t pair) {
    schema::CollisionEvent ev{};
    ev.time = t;
    ev.position[0] = x[0];
    ev.position[1] = x[1];
    ev.position[2] = x[2];
    ev.energy_normal = e;
    ev.pair = pair;
    return ev;
}

/// The chosen events in time order, evenly spaced in [0.2, 0.6) (the first at 0.2 exactly).
inline std::vector<schema::CollisionEvent> chosen_events() {
    std::vector<schema::CollisionEvent> out;
    std::vector<const Chosen*> order;
    for (const auto& c : chosen()) {
        for (int n = 0; n < c.count; ++n) {
            order.push_back(&c);
        }
    }
    // Interleave deterministically: stride through the list with a step coprime to its size.
    const std::size_t m = order.size();
    for (std::size_t k = 0; k < m; ++k) {
        const Chosen* c = order[(k * 11) % m];
        out.push_back(event_at(0.2 + 0.4 * static_cast<double>(k) / static_cast<double>(m),
                               centre(c->cell), c->energy, c->pair));
    }
    return out;
}

/// Writes the "known" run (chunks of 256 rows, an index entry every 64 rows).
inline void write_known_run(const std::filesystem::path& path) {
    auto writer = schema::RunFileWriter::create(path, known_meta(), {256, 64, {}});
    schema::EventBatch batch;
    const auto huge_at = centre({10, 10, 5});
    for (int k = 0; k < 3000; ++k) {
        batch.events.push_back(event_at(0.2 * k / 3000.0, huge_at, kHuge, 1));
    }
    const auto mid = chosen_events();
    batch.events.insert(batch.events.end(), mid.begin(), mid.end());
    batch.events.push_back(event_at(0.6, huge_at, kHuge, 1));
    for (int k = 1; k <= 3000; ++k) {
        batch.events.push_back(event_at(0.6 + 0.4 * k / 3001.0, huge_at, kHuge, 1));
    }
    writer.append_events(batch);
    for (int f = 0; f < 10; ++f) {
        schema::Frame frame;
        frame.time = f / 10.0;
        for (const auto& p : particles()) {
            const auto x = centre(p.cell);
            frame.position.insert(frame.position.end(), x.begin(), x.end());
            frame.velocity.insert(frame.velocity.end(), {0.0f, 0.0f, 0.0f});
        }
        writer.append_frame(frame);
    }
    writer.close(1.0);
}

/// Σ energy (double) of the chosen events with pair `pair` in the cells accepted by `in`.
template <typename Pred>
double chosen_energy(std::uint8_t pair, Pred in) {
    double e = 0.0;
    for (const auto& c : chosen()) {
        if (c.pair == pair && in(c.cell)) {
            e += static_cast<double>(c.energy) * c.count;
        }
    }
    return e;
}

} // namespace drumbeat::test
