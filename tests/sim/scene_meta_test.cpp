// Simulation::run_meta carries the scene twice: re-serialised (scene_json, /meta/scene) and the
// scene file's text as given (scene_source, /meta/scene_source), before any --set override.
#include "drumbeat/schema/scene_loader.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <fstream>
#include <iterator>
#include <string>

using namespace drumbeat;

TEST_CASE("run_meta keeps the scene file's text and the scene as run", "[unit]") {
    const auto path = test::source_dir() / "tests/scenes/two-sphere-impact.json";
    std::ifstream in(path, std::ios::binary);
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    const auto scene = schema::SceneLoader::load_file(path, {"drum.speed_rpm=7"});
    const sim::Simulation s(scene);
    const auto meta = s.run_meta();
    CHECK(meta.scene_source == text);
    CHECK(nlohmann::json::parse(meta.scene_json)["drum"]["speed_rpm"] == 7);
}
