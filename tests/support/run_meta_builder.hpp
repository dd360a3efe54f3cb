#pragma once
/// @file run_meta_builder.hpp
/// The one synthetic `schema::RunMeta` of the tests. A builder starts from the standard synthetic
/// run and each setter overrides one part:
///
///     run id "f11e5eed", scene {"name": "synthetic"}, software "test", seed 0, schema version 0
///     (the writers stamp their own), a drum of 0.2 × 0.05 m at 40 rpm (4.18879 rad/s), frames
///     and segments every 0.01 s, two species — "media" (steel, 8 mm, 7800 kg/m³) and
///     "abrasive" (glass, 3 mm, 2500 kg/m³) — and no particles.
///
/// The pair table always follows the species (schema::PairTable of their names); a particle's
/// radius is half its species' diameter unless radii are given. Example:
///
///     const auto meta = test::RunMetaBuilder().run_id("c0ffee").drum(0.3,
///     0.1).particles(40).build();
#include "drumbeat/schema/run_meta.hpp"
#include "drumbeat/schema/version.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace drumbeat::test {

class RunMetaBuilder {
public:
    RunMetaBuilder() {
        m_meta.run_id = "f11e5eed";
        m_meta.scene_json = R"({"name": "synthetic"})";
        m_meta.software_version = "test";
        m_meta.drum_diameter = 0.2;
        m_meta.drum_length = 0.05;
        m_meta.drum_speed = 4.18879;
        m_meta.frame_interval = 0.01;
        m_meta.segment_interval = 0.01;
        m_meta.species = {{"media", "media", "steel", 0.008, 7800.0},
                          {"abrasive", "abrasive", "glass", 0.003, 2500.0}};
    }

    RunMetaBuilder& run_id(std::string id) {
        m_meta.run_id = std::move(id);
        return *this;
    }
    /// schema::kSchemaVersion, as a stream's hello carries it.
    RunMetaBuilder& current_schema() {
        m_meta.schema_version = schema::kSchemaVersion;
        return *this;
    }
    RunMetaBuilder& scene_json(std::string json) {
        m_meta.scene_json = std::move(json);
        return *this;
    }
    RunMetaBuilder& scene_source(std::string source) {
        m_meta.scene_source = std::move(source);
        return *this;
    }
    RunMetaBuilder& software_version(std::string version) {
        m_meta.software_version = std::move(version);
        return *this;
    }
    RunMetaBuilder& seed(std::uint64_t seed) {
        m_meta.seed = seed;
        return *this;
    }
    /// Diameter and length (m).
    RunMetaBuilder& drum(double diameter, double length) {
        m_meta.drum_diameter = diameter;
        m_meta.drum_length = length;
        return *this;
    }
    /// Drum speed (rad/s).
    RunMetaBuilder& speed(double omega) {
        m_meta.drum_speed = omega;
        return *this;
    }
    /// Frame and segment intervals (s).
    RunMetaBuilder& intervals(double frame, double segment) {
        m_meta.frame_interval = frame;
        m_meta.segment_interval = segment;
        return *this;
    }
    /// Replaces the species (and so the pair table).
    RunMetaBuilder& species(std::vector<schema::SpeciesInfo> species) {
        m_meta.species = std::move(species);
        return *this;
    }
    /// Particles by species index; radii half the species' diameters.
    RunMetaBuilder& particles(std::vector<std::uint8_t> species) {
        m_species = std::move(species);
        m_radius.reset();
        return *this;
    }
    /// Particles by species index with their own radii (m).
    RunMetaBuilder& particles(std::vector<std::uint8_t> species, std::vector<float> radius) {
        m_species = std::move(species);
        m_radius = std::move(radius);
        return *this;
    }
    /// `count` particles, particle k of species `species_of(k)`.
    RunMetaBuilder& particles(std::size_t count,
                              const std::function<std::uint8_t(std::size_t)>& species_of) {
        std::vector<std::uint8_t> s(count);
        for (std::size_t k = 0; k < count; ++k) {
            s[k] = species_of(k);
        }
        return particles(std::move(s));
    }
    /// `count` particles: the first quarter species 0, the rest species 1 (the synthetic run's
    /// mix).
    RunMetaBuilder& particles(std::size_t count) {
        return particles(count,
                         [count](std::size_t k) -> std::uint8_t { return 4 * k < count ? 0 : 1; });
    }

    [[nodiscard]] schema::RunMeta build() const {
        schema::RunMeta meta = m_meta;
        std::vector<std::string> names;
        for (const auto& s : meta.species) {
            names.push_back(s.name);
        }
        meta.pairs = schema::PairTable(names);
        meta.particles.species = m_species;
        if (m_radius) {
            meta.particles.radius = *m_radius;
        } else {
            meta.particles.radius.clear();
            for (const std::uint8_t s : m_species) {
                meta.particles.radius.push_back(
                    static_cast<float>(0.5 * meta.species.at(s).diameter));
            }
        }
        return meta;
    }

private:
    schema::RunMeta m_meta;
    std::vector<std::uint8_t> m_species;
    std::optional<std::vector<float>> m_radius;
};

} // namespace drumbeat::test
