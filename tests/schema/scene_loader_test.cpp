// SceneLoader on good scenes: every shipped scene loads, fields land where the format says,
// defaults match scene.hpp / docs/SCENE_FORMAT.md, and --set overrides behave.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/scene_loader.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <filesystem>

using drumbeat::ConfigError;
using drumbeat::schema::RollingModel;
using drumbeat::schema::SceneLoader;
using nlohmann::json;

namespace {

// A minimal valid scene: only required keys.
const char* const kMinimal = R"({
  "schema_version": 1,
  "drum": {"diameter": 0.2, "length": 0.1, "speed_rpm": 30, "material": "steel"},
  "materials": {"steel": {"density": 7800, "shear_modulus": 8e10, "poisson": 0.3}},
  "species": [{"name": "ball", "diameter": 0.01, "material": "steel", "role": "media"}],
  "composition": {"fill_fraction": 0.1},
  "interactions": [
    {"pair": ["ball", "ball"], "restitution": 0.8, "static_friction": 0.3, "rolling_friction": 0},
    {"pair": ["wall", "ball"], "restitution": 0.7, "static_friction": 0.4, "rolling_friction": 0}
  ],
  "time": {"duration": 1}
})";

} // namespace

TEST_CASE("Every shipped scene and test scene loads", "[unit]") {
    const auto root = drumbeat::test::source_dir();
    int loaded = 0;
    for (const auto* dir : {"scenes", "tests/scenes"}) {
        for (const auto& entry : std::filesystem::directory_iterator(root / dir)) {
            if (entry.path().extension() != ".json") {
                continue;
            }
            INFO(entry.path().string());
            const auto scene = SceneLoader::load_file(entry.path());
            CHECK(scene.name == entry.path().stem().string());
            CHECK_FALSE(scene.description.empty());
            ++loaded;
        }
    }
    CHECK(loaded >= 8); // 4 paper scenes + demo + 3 test scenes
}

TEST_CASE("Paper scene F10-n40 carries Table I", "[unit]") {
    const auto s =
        SceneLoader::load_file(drumbeat::test::source_dir() / "scenes/paper-F10-n40.json");
    CHECK(s.drum.diameter == 0.4);
    CHECK(s.drum.length == 0.4);
    CHECK(s.drum.speed_rpm == 40);
    REQUIRE(s.species.size() == 2);
    CHECK(s.species[0].name == "abrasive");
    CHECK(s.species[0].diameter == 0.006);
    CHECK(s.species[0].role == "abrasive");
    CHECK(s.species[1].name == "media");
    CHECK(s.species[1].diameter == 0.012);
    const auto& glass = s.materials.at(static_cast<std::size_t>(s.species[0].material));
    CHECK(glass.density == 2500);
    CHECK(glass.shear_modulus == 22e9);
    CHECK(glass.poisson == 0.25);
    const auto& drum = s.materials.at(static_cast<std::size_t>(s.drum.material));
    CHECK(drum.name == "acrylic");
    CHECK(drum.density == 1250);
    CHECK(drum.shear_modulus == 3e9);
    CHECK(drum.poisson == 0.35);
    CHECK(s.interaction(0, 0).restitution == 0.91);
    CHECK(s.interaction(1, 1).restitution == 0.727);
    CHECK(s.interaction(1, 0).restitution == 0.8185);
    CHECK(s.interaction(0, -1).restitution == 0.90);
    CHECK(s.interaction(1, -1).restitution == 0.722);
    CHECK(s.interaction(0, 1).static_friction == 0.435);
    CHECK(s.interaction(0, -1).static_friction == 0.50);
    CHECK(s.interaction(1, 1).rolling_friction == 0.01);
    CHECK(s.interaction(1, -1).rolling_friction == 0.055);
    CHECK(s.contact.rolling == RollingModel::rvd);
    CHECK(s.time.duration == 30);
    CHECK(s.time.step_fraction == 0.25);
    CHECK(s.composition.fill_fraction == 0.10);
    CHECK(s.composition.packing_fraction == 0.60);
    CHECK(s.composition.volume_share == std::vector<double>{0.5, 0.5});
    // G softened to 3e8 (docs/STUDY.md), the acrylic wall by the same factor; 0.5 s spin-up.
    CHECK(s.stiffness_scale() == Approx(3e8 / 22e9).epsilon(1e-12));
    CHECK(s.used_shear_modulus(s.drum.material) == Approx(3e9 * 3e8 / 22e9).epsilon(1e-12));
    CHECK(s.drum.spin_up == 0.5);
    CHECK(s.source.at("drum").at("speed_rpm") == 40);
}

TEST_CASE("Optional keys take the documented defaults", "[unit]") {
    const auto s = SceneLoader::parse(json::parse(kMinimal), "dir/minimal.json");
    CHECK(s.name == "minimal");
    CHECK(s.description.empty());
    CHECK(s.seed == 1);
    CHECK(s.gravity == drumbeat::schema::Vec3d{0, -9.81, 0});
    CHECK(s.composition.packing_fraction == 0.60);
    CHECK(s.composition.volume_share == std::vector<double>{1.0});
    CHECK(s.contact.rolling == RollingModel::rvd);
    CHECK_FALSE(s.contact.clamp_tension);
    CHECK(s.time.step_fraction == 0.25);
    CHECK_FALSE(s.time.step.has_value());
    CHECK(s.time.settle_time == 0.5);
    CHECK(s.stiffness_scale() == 1.0);
    CHECK(s.output.frame_interval == 0.05);
    CHECK(s.output.segment_interval == 0.01);
    CHECK_FALSE(s.output.event_ids);
    CHECK(s.output.compression == drumbeat::schema::kDefaultCompression);
    CHECK(s.particles.empty());
    CHECK(s.decomposition.balance == drumbeat::schema::SlabBalance::work);
    CHECK(s.source == json::parse(kMinimal));
}

TEST_CASE("decomposition.balance reads count and work", "[unit]") {
    for (const auto& [name, balance] : {std::pair{"count", drumbeat::schema::SlabBalance::count},
                                        std::pair{"work", drumbeat::schema::SlabBalance::work}}) {
        json doc = json::parse(kMinimal);
        doc["decomposition"] = {{"balance", name}};
        CHECK(SceneLoader::parse(doc, "dir/minimal.json").decomposition.balance == balance);
    }
    json doc = json::parse(kMinimal);
    doc["decomposition"] = json::object(); // the object alone: the default
    CHECK(SceneLoader::parse(doc, "dir/minimal.json").decomposition.balance ==
          drumbeat::schema::SlabBalance::work);
    CHECK(SceneLoader::parse(doc, "dir/minimal.json").decomposition.tolerance == 0.02);
    doc["decomposition"] = {{"tolerance", 0.0}};
    CHECK(SceneLoader::parse(doc, "dir/minimal.json").decomposition.tolerance == 0.0);
    doc["decomposition"] = {{"tolerance", 1.0}};
    CHECK(SceneLoader::parse(doc, "dir/minimal.json").decomposition.tolerance == 1.0);
}

TEST_CASE("Explicit particles load with their velocities", "[unit]") {
    const auto s = SceneLoader::load_file(drumbeat::test::source_dir() /
                                          "tests/scenes/two-sphere-impact.json");
    REQUIRE(s.particles.size() == 2);
    CHECK(s.particles[0].species == 0);
    CHECK(s.particles[0].position == drumbeat::schema::Vec3d{-0.004, 0, 0.05});
    CHECK(s.particles[1].velocity == drumbeat::schema::Vec3d{-0.5, 0, 0});
    CHECK(s.particles[1].angular_velocity == drumbeat::schema::Vec3d{0, 0, 0});
    CHECK(s.drum.speed_rpm == 0);
    CHECK(s.gravity == drumbeat::schema::Vec3d{0, 0, 0});
    CHECK(s.contact.rolling == RollingModel::none);
}

TEST_CASE("Overrides: dotted paths, pointers, JSON or string values", "[unit]") {
    json doc = json::parse(kMinimal);
    CHECK(SceneLoader::to_pointer("drum.speed_rpm") == "/drum/speed_rpm");
    CHECK(SceneLoader::to_pointer("species.0.diameter") == "/species/0/diameter");
    CHECK(SceneLoader::to_pointer("/a~1b") == "/a~1b");
    CHECK(SceneLoader::to_pointer("a/b.c") == "/a~1b/c");

    SceneLoader::apply_override(doc, "drum.speed_rpm", "80");
    CHECK(doc["drum"]["speed_rpm"] == 80);
    SceneLoader::apply_override(doc, "/species/0/diameter", "0.02");
    CHECK(doc["species"][0]["diameter"] == 0.02);
    SceneLoader::apply_override(doc, "species.0.role", "abrasive"); // not JSON -> string
    CHECK(doc["species"][0]["role"] == "abrasive");
    SceneLoader::apply_assignment(doc, "time.step=1e-6"); // a new, known key
    CHECK(doc["time"]["step"] == 1e-6);
    SceneLoader::apply_assignment(doc, "contact={\"rolling_model\": \"none\"}"); // new object
    const auto s = SceneLoader::parse(doc, "minimal.json");
    CHECK(s.drum.speed_rpm == 80);
    CHECK(s.species[0].diameter == 0.02);
    CHECK(s.time.step.value() == 1e-6);
    CHECK(s.contact.rolling == RollingModel::none);
    CHECK(s.source["drum"]["speed_rpm"] == 80);
}

TEST_CASE("Overrides of unknown paths are ConfigErrors at the path", "[unit]") {
    json doc = json::parse(kMinimal);
    const json before = doc;
    const auto expect = [&](const std::string& assignment, const std::string& pointer,
                            const std::string& words) {
        INFO(assignment);
        try {
            SceneLoader::apply_assignment(doc, assignment);
            FAIL("no ConfigError");
        } catch (const ConfigError& e) {
            CHECK(e.pointer() == pointer);
            CHECK_THAT(e.what(), Catch::Contains(words));
            CHECK_THAT(e.what(), Catch::Contains("--set"));
        }
        CHECK(doc == before); // a rejected override leaves the document alone
    };
    expect("drum.speed=80", "/drum/speed", "did you mean \"speed_rpm\"");
    expect("drums.speed_rpm=80", "/drums", "no such object");
    expect("species.3.diameter=0.1", "/species/3", "no such object");
    expect("species.5=1", "/species/5", "allowed: 0 to 0");
    expect("colour=1", "/colour", "unknown key");
    expect("time.step=-1", "/time/step", "> 0");
    expect("no_equals_sign", "", "KEY=VALUE");
}

TEST_CASE("load_file applies overrides and reports unreadable files", "[unit]") {
    const auto path = drumbeat::test::source_dir() / "scenes/demo.json";
    const auto s = SceneLoader::load_file(path, {"drum.speed_rpm=55", "seed=7"});
    CHECK(s.drum.speed_rpm == 55);
    CHECK(s.seed == 7);
    CHECK(s.source["seed"] == 7);
    CHECK_THROWS_AS(SceneLoader::load_file("/nonexistent/scene.json"), drumbeat::IoError);
}
