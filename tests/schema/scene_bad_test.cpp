// Bad scenes: each patch of a good scene must throw ConfigError at the exact RFC 6901 pointer,
// with a one-line message that names the source and says what is allowed.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/scene_loader.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

using drumbeat::ConfigError;
using drumbeat::schema::SceneLoader;
using nlohmann::json;

namespace {

json read_json(const char* relative) {
    std::ifstream in(drumbeat::test::source_dir() / relative);
    return json::parse(in);
}

struct BadCase {
    const char* name;
    const char* base; ///< scene file the patch starts from
    std::function<void(json&)> patch;
    const char* pointer;
    const char* words; ///< must appear in the message
};

void expect_config_error(const std::function<void()>& load, const std::string& pointer,
                         const std::string& words, const std::string& source) {
    try {
        load();
        FAIL("no ConfigError thrown");
    } catch (const ConfigError& e) {
        const std::string msg = e.what();
        CHECK(e.pointer() == pointer);
        CHECK_THAT(msg, Catch::Contains(words));
        CHECK_THAT(msg, Catch::Contains(source));
        CHECK(msg.find('\n') == std::string::npos);
    }
}

const char* const kTiny = "tests/scenes/tiny-drum.json";
const char* const kTwo = "tests/scenes/two-sphere-impact.json";

const std::vector<BadCase>& bad_cases() {
    static const std::vector<BadCase> cases = {
        {"missing key", kTiny, [](json& j) { j["drum"].erase("diameter"); }, "/drum/diameter",
         "required key \"diameter\" is missing"},
        {"wrong type", kTiny, [](json& j) { j["drum"]["length"] = "long"; }, "/drum/length",
         "expected a number, got string \"long\""},
        {"null for a number", kTiny, [](json& j) { j["drum"]["length"] = nullptr; },
         "/drum/length", "expected a number, got null; allowed"},
        {"null for an object", kTiny, [](json& j) { j["drum"] = nullptr; }, "/drum",
         "expected an object, got null; allowed"},
        {"negative diameter", kTiny, [](json& j) { j["species"][0]["diameter"] = -0.006; },
         "/species/0/diameter", "value -0.006 is out of range; allowed: > 0 m"},
        {"restitution 0", kTiny, [](json& j) { j["interactions"][0]["restitution"] = 0; },
         "/interactions/0/restitution", "allowed: (0, 1]"},
        {"restitution 1.5", kTiny, [](json& j) { j["interactions"][3]["restitution"] = 1.5; },
         "/interactions/3/restitution", "value 1.5 is out of range; allowed: (0, 1]"},
        {"unknown species in interaction", kTiny,
         [](json& j) { j["interactions"][2]["pair"][1] = "ore"; }, "/interactions/2/pair/1",
         "unknown species \"ore\""},
        {"missing interaction", kTiny,
         [](json& j) { j["interactions"].erase(j["interactions"].begin() + 4); }, "/interactions",
         "no interaction for pair media-wall"},
        {"duplicate interaction", kTiny,
         [](json& j) {
             json dup = j["interactions"][2];
             dup["pair"] = {"media", "abrasive"}; // same pair, other order
             j["interactions"].push_back(dup);
         },
         "/interactions/5/pair", "duplicate interaction"},
        {"fill that cannot fit", kTiny,
         [](json& j) {
             j["drum"]["diameter"] = 0.03;
             j["drum"]["length"] = 0.03;
             j["composition"]["fill_fraction"] = 0.6;
         },
         "/composition/fill_fraction", "cannot fit"},
        {"unknown top-level key", kTiny, [](json& j) { j["colour"] = "red"; }, "/colour",
         "unknown key \"colour\""},
        {"unknown nested key", kTiny, [](json& j) { j["drum"]["sped_rpm"] = 4; }, "/drum/sped_rpm",
         "did you mean \"speed_rpm\""},
        {"bad rpm", kTiny, [](json& j) { j["drum"]["speed_rpm"] = -40; }, "/drum/speed_rpm",
         "allowed: >= 0 rev/min"},
        {"Poisson 0.5", kTiny, [](json& j) { j["materials"]["glass"]["poisson"] = 0.5; },
         "/materials/glass/poisson", "allowed: (-1, 0.5)"},
        {"duplicate species name", kTiny, [](json& j) { j["species"][1]["name"] = "abrasive"; },
         "/species/1/name", "duplicate species name"},
        {"species named wall", kTiny, [](json& j) { j["species"][0]["name"] = "wall"; },
         "/species/0/name", "reserved name \"wall\""},
        {"bad species characters", kTiny, [](json& j) { j["species"][0]["name"] = "ab-rasive"; },
         "/species/0/name", "letters, digits and '_'"},
        {"bad role", kTiny, [](json& j) { j["species"][0]["role"] = "ore"; }, "/species/0/role",
         "allowed: media, abrasive"},
        {"unknown material", kTiny, [](json& j) { j["species"][1]["material"] = "steel"; },
         "/species/1/material", "unknown material \"steel\"; allowed: acrylic, glass"},
        {"particle outside drum", kTwo, [](json& j) { j["particles"][0]["position"][0] = -0.048; },
         "/particles/0/position", "outside the drum"},
        {"particle beyond end cap", kTwo, [](json& j) { j["particles"][1]["position"][2] = 0.099; },
         "/particles/1/position", "outside the drum"},
        {"overlapping particles", kTwo, [](json& j) { j["particles"][1]["position"][0] = 0.001; },
         "/particles/1/position", "overlaps particle 0"},
        {"unknown rolling model", kTiny, [](json& j) { j["contact"]["rolling_model"] = "rvd2"; },
         "/contact/rolling_model", "allowed: none, rvd, constant_torque, ai_type_a"},
        {"unknown slab balance", kTiny, [](json& j) { j["decomposition"]["balance"] = "time"; },
         "/decomposition/balance", "unknown slab balance \"time\"; allowed: count, work"},
        {"slab balance not a string", kTiny, [](json& j) { j["decomposition"]["balance"] = 1; },
         "/decomposition/balance", "string"},
        {"negative slab tolerance", kTiny, [](json& j) { j["decomposition"]["tolerance"] = -0.01; },
         "/decomposition/tolerance", "allowed: [0, 1]"},
        {"slab tolerance above 1", kTiny, [](json& j) { j["decomposition"]["tolerance"] = 2; },
         "/decomposition/tolerance", "allowed: [0, 1]"},
        {"unknown decomposition key", kTiny,
         [](json& j) { j["decomposition"]["balanse"] = "work"; }, "/decomposition/balanse",
         "did you mean"},
        {"schema_version 2", kTiny, [](json& j) { j["schema_version"] = 2; }, "/schema_version",
         "allowed: 1"},
        {"schema_version missing", kTiny, [](json& j) { j.erase("schema_version"); },
         "/schema_version", "required key"},
        {"step_fraction 0", kTiny, [](json& j) { j["time"]["step_fraction"] = 0; },
         "/time/step_fraction", "allowed: (0, 1]"},
        {"species bigger than drum", kTiny, [](json& j) { j["species"][1]["diameter"] = 0.05; },
         "/species/1/diameter", "does not fit in the drum"},
        {"density 0", kTiny, [](json& j) { j["materials"]["glass"]["density"] = 0; },
         "/materials/glass/density", "allowed: > 0 kg/m^3"},
        {"shear modulus negative", kTiny,
         [](json& j) { j["materials"]["acrylic"]["shear_modulus"] = -3e9; },
         "/materials/acrylic/shear_modulus", "allowed: > 0 Pa"},
        {"negative friction", kTiny,
         [](json& j) { j["interactions"][1]["static_friction"] = -0.1; },
         "/interactions/1/static_friction", "allowed: >= 0"},
        {"fill above 0.6", kTiny, [](json& j) { j["composition"]["fill_fraction"] = 0.7; },
         "/composition/fill_fraction", "allowed: (0, 0.6]"},
        {"packing 0.8", kTiny, [](json& j) { j["composition"]["packing_fraction"] = 0.8; },
         "/composition/packing_fraction", "allowed: (0.3, 0.74]"},
        {"negative duration", kTiny, [](json& j) { j["time"]["duration"] = -1; }, "/time/duration",
         "allowed: >= 0 s"},
        {"frame interval 0", kTiny, [](json& j) { j["output"]["frame_interval"] = 0; },
         "/output/frame_interval", "allowed: > 0 s"},
        {"unknown compression", kTiny, [](json& j) { j["output"]["compression"] = "zip"; },
         "/output/compression", "allowed: none, deflate, lz4"},
        {"compression not a string", kTiny, [](json& j) { j["output"]["compression"] = 4; },
         "/output/compression", "string"},
        {"volume ratio of unknown species", kTiny,
         [](json& j) { j["composition"]["volume_ratio"]["ore"] = 1; },
         "/composition/volume_ratio/ore", "unknown species \"ore\""},
        {"composition and particles", kTwo,
         [](json& j) {
             j["composition"] = {{"fill_fraction", 0.1}};
         },
         "/particles", "allowed: one of them"},
        {"wall-wall pair", kTiny,
         [](json& j) {
             j["interactions"][0]["pair"] = {"wall", "wall"};
         },
         "/interactions/0/pair", "at least one species"},
        {"gravity of two numbers", kTiny,
         [](json& j) {
             j["gravity"] = {0, -9.81};
         },
         "/gravity", "array of 3 numbers"},
        {"unknown stiffness material", kTiny, [](json& j) { j["stiffness"]["material"] = "glas"; },
         "/stiffness/material", "did you mean \"glass\""},
        {"pointer escaping of a material name", kTiny,
         [](json& j) {
             j["materials"]["gl/a~ss"] = {
                 {"density", -1}, {"shear_modulus", 1e9}, {"poisson", 0.2}};
         },
         "/materials/gl~1a~0ss/density", "allowed: > 0"},
        {"clamp_tension not a boolean", kTiny, [](json& j) { j["contact"]["clamp_tension"] = 1; },
         "/contact/clamp_tension", "allowed: true or false"},
    };
    return cases;
}

} // namespace

TEST_CASE("Bad scenes throw ConfigError at the bad key's pointer", "[unit]") {
    std::set<std::string> names;
    for (const auto& c : bad_cases()) {
        names.insert(c.name);
        SECTION(c.name) {
            json doc = read_json(c.base);
            REQUIRE_NOTHROW(SceneLoader::parse(doc, "bad.json")); // the base is good
            c.patch(doc);
            expect_config_error([&] { (void)SceneLoader::parse(doc, "bad.json"); }, c.pointer,
                                c.words, "bad.json");
        }
    }
    CHECK(names.size() >= 22);
}

TEST_CASE("Non-JSON text names the file, line and column", "[unit]") {
    const std::string text = "{\n  \"schema_version\": 1,\n  \"drum\": {diameter: 0.4}\n}\n";
    expect_config_error([&] { (void)SceneLoader::parse_text(text, "broken.json"); }, "",
                        "line 3, column 12", "broken.json");
    const std::string file =
        (drumbeat::test::source_dir() / "tests/scenes/bad/not-json.json").string();
    expect_config_error([&] { (void)SceneLoader::load_file(file); }, "", "not valid JSON", file);
}

TEST_CASE("A document that is not an object is rejected at the root", "[unit]") {
    expect_config_error(
        [] {
            (void)SceneLoader::parse(json::array({1, 2}), "list.json");
        },
        "", "expected an object", "list.json");
}

TEST_CASE("The bad-scene file for the CLI test is bad where it says", "[unit]") {
    const std::string file =
        (drumbeat::test::source_dir() / "tests/scenes/bad/negative-diameter.json").string();
    expect_config_error([&] { (void)SceneLoader::load_file(file); }, "/species/0/diameter",
                        "allowed: > 0 m", file);
}
