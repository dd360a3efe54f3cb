// RunMeta <-> JSON (run_meta_json.hpp): exact round trip, the documented key layout, and a
// SchemaMismatch that names the field for each kind of defect.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_meta_json.hpp"
#include "drumbeat/schema/version.hpp"
#include "run_meta_builder.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>

using drumbeat::SchemaMismatch;
using namespace drumbeat::schema;
using nlohmann::json;

namespace {

RunMeta sample_meta() {
    return drumbeat::test::RunMetaBuilder()
        .current_schema()
        .run_id("0123456789abcdef0123456789abcdef")
        .scene_json(R"({"name": "tiny", "drum": {"diameter": 0.3}})")
        .software_version("0.1.0")
        .seed(std::numeric_limits<std::uint64_t>::max()) // exact only if kept as an integer
        .drum(0.3, 0.2)
        .speed(40.0 * 2.0 * M_PI / 60.0) // not a short decimal: tests 17-digit output
        .intervals(0.05, 0.01)
        .species({{"media", "media", "glass", 0.01, 2500.0},
                  {"abrasive", "abrasive", "glass", 0.005, 2480.5}})
        .particles({0, 1, 1, 0, 1}, {0.005f, 0.0025f, 0.0025f * 1.0001f, 0.005f, 1e-3f / 3.0f})
        .build();
}

void require_same(const RunMeta& a, const RunMeta& b) {
    CHECK(a.schema_version == b.schema_version);
    CHECK(a.run_id == b.run_id);
    CHECK(a.scene_json == b.scene_json);
    CHECK(a.software_version == b.software_version);
    CHECK(a.seed == b.seed);
    CHECK(a.drum_diameter == b.drum_diameter);
    CHECK(a.drum_length == b.drum_length);
    CHECK(a.drum_speed == b.drum_speed);
    CHECK(a.frame_interval == b.frame_interval);
    CHECK(a.segment_interval == b.segment_interval);
    REQUIRE(a.species.size() == b.species.size());
    for (std::size_t k = 0; k < a.species.size(); ++k) {
        CHECK(a.species[k].name == b.species[k].name);
        CHECK(a.species[k].role == b.species[k].role);
        CHECK(a.species[k].material == b.species[k].material);
        CHECK(a.species[k].diameter == b.species[k].diameter);
        CHECK(a.species[k].density == b.species[k].density);
    }
    REQUIRE(a.pairs.size() == b.pairs.size());
    for (std::size_t k = 0; k < a.pairs.size(); ++k) {
        CHECK(a.pairs[k].name == b.pairs[k].name);
        CHECK(a.pairs[k].first == b.pairs[k].first);
        CHECK(a.pairs[k].second == b.pairs[k].second);
    }
    CHECK(a.particles.species == b.particles.species);
    REQUIRE(a.particles.radius.size() == b.particles.radius.size());
    CHECK(std::memcmp(a.particles.radius.data(), b.particles.radius.data(),
                      a.particles.radius.size() * sizeof(float)) == 0);
}

} // namespace

TEST_CASE("RunMeta survives JSON text exactly", "[unit]") {
    const RunMeta meta = sample_meta();
    const std::string text = run_meta_to_json(meta).dump();
    const RunMeta back = run_meta_from_json(json::parse(text));
    require_same(meta, back);
    // ADL hooks give the same thing.
    const json j = meta;
    require_same(meta, j.get<RunMeta>());
}

TEST_CASE("RunMeta JSON has the documented keys", "[unit]") {
    const json j = run_meta_to_json(sample_meta());
    CHECK(j.at("schema_version") == 1);
    CHECK(j.at("drum").at("diameter") == 0.3);
    CHECK(j.at("drum").at("length") == 0.2);
    CHECK(j.at("scene").is_string());
    CHECK(j.at("species").at(1).at("name") == "abrasive");
    CHECK(j.at("species").at(1).at("density") == 2480.5);
    // PairTable({"media","abrasive"}): media-media, abrasive-media, abrasive-abrasive, then walls.
    CHECK(j.at("pairs").size() == 5);
    CHECK(j.at("pairs").at(1).at("name") == "abrasive-media");
    CHECK(j.at("pairs").at(3).at("name") == "media-wall");
    CHECK(j.at("pairs").at(3).at("second") == -1);
    CHECK(j.at("particles").at("species") == json::array({0, 1, 1, 0, 1}));
    CHECK(j.at("particles").at("radius").size() == 5);
}

TEST_CASE("RunMeta JSON validation names the field", "[unit]") {
    struct Case {
        const char* name;
        std::function<void(json&)> mutate;
        const char* expected; // substring of the error message
    };
    const std::vector<Case> cases = {
        {"not an object", [](json& j) { j = json::array(); }, "expected an object"},
        {"missing seed", [](json& j) { j.erase("seed"); }, "/seed: missing key"},
        {"version 2", [](json& j) { j["schema_version"] = 2; }, "speaks version 1"},
        {"run id short", [](json& j) { j["run_id"] = "abc"; }, "/run_id"},
        {"negative seed", [](json& j) { j["seed"] = -1; }, "/seed"},
        {"drum diameter string", [](json& j) { j["drum"]["diameter"] = "0.3"; },
         "/drum/diameter: expected a number"},
        {"drum length negative", [](json& j) { j["drum"]["length"] = -0.2; }, "/drum/length"},
        {"missing drum speed", [](json& j) { j["drum"].erase("speed"); }, "/drum/speed"},
        {"frame interval null", [](json& j) { j["frame_interval"] = nullptr; }, "/frame_interval"},
        {"scene not a string", [](json& j) { j["scene"] = json::object(); }, "/scene"},
        {"bad role", [](json& j) { j["species"][1]["role"] = "ore"; }, "/species/1/role"},
        {"negative density", [](json& j) { j["species"][0]["density"] = -1.0; },
         "/species/0/density"},
        {"species not array", [](json& j) { j["species"] = 3; }, "/species: expected an array"},
        {"pair first out of range", [](json& j) { j["pairs"][2]["first"] = 2; }, "/pairs/2/first"},
        {"pair second below wall", [](json& j) { j["pairs"][0]["second"] = -2; },
         "/pairs/0/second"},
        {"duplicate pair name", [](json& j) { j["pairs"][1]["name"] = "media-media"; }, "twice"},
        {"particle species out of range", [](json& j) { j["particles"]["species"][4] = 2; },
         "/particles/species/4"},
        {"radius count", [](json& j) { j["particles"]["radius"].erase(0); }, "radii"},
        {"radius negative", [](json& j) { j["particles"]["radius"][2] = -1.0; },
         "/particles/radius/2"},
    };
    for (const Case& c : cases) {
        INFO(c.name);
        json j = run_meta_to_json(sample_meta());
        c.mutate(j);
        CHECK_THROWS_AS(run_meta_from_json(j), SchemaMismatch);
        CHECK_THROWS_WITH(run_meta_from_json(j), Catch::Contains(c.expected));
    }
}
