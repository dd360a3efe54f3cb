// Scene input at the edges: `--set` paths nlohmann cannot follow, JSON too deep or with a repeated
// key, and scenes whose step count, particle count or memory exceed the documented limits. Each
// must be one ConfigError at the key to change, never a library exception or a crash.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/scene_figures.hpp"
#include "drumbeat/schema/scene_loader.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <fstream>
#include <string>
#include <vector>

using drumbeat::ConfigError;
using drumbeat::schema::Scene;
using drumbeat::schema::SceneFigures;
using drumbeat::schema::SceneLoader;
using nlohmann::json;

namespace {

std::filesystem::path tiny() {
    return drumbeat::test::source_dir() / "tests/scenes/tiny-drum.json";
}

/// The ConfigError `f` throws (FAIL when it throws nothing or something else).
ConfigError config_error(const std::function<void()>& f) {
    try {
        f();
    } catch (const ConfigError& e) {
        const std::string what = e.what();
        CHECK(what.find('\n') == std::string::npos);
        CHECK(what.find("json.exception") == std::string::npos);
        return e;
    }
    FAIL("no ConfigError");
    throw;
}

ConfigError figures_error(const std::vector<std::string>& overrides) {
    return config_error([&] { (void)SceneFigures(SceneLoader::load_file(tiny(), overrides)); });
}

ConfigError set_error(const std::string& assignment) {
    json doc = SceneLoader::parse_text(
        R"({"species": [{"diameter": 1}, {"diameter": 2}], "drum": {"diameter": 1}, "list": []})",
        "doc.json");
    const json before = doc;
    const auto e = config_error([&] { SceneLoader::apply_assignment(doc, assignment); });
    CHECK(doc == before);
    return e;
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
    const auto path = drumbeat::test::fresh_temp_dir("scene-limits") / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

std::string file_text(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

} // namespace

TEST_CASE("scene --set: an index past every integer range is one ConfigError at the key",
          "[unit]") {
    const auto e = set_error("species.99999999999999999999.diameter=1");
    CHECK(e.pointer() == "/species/99999999999999999999");
    CHECK_THAT(e.what(), Catch::Contains("--set species.99999999999999999999.diameter") &&
                             Catch::Contains("allowed: an index 0 to 1 at /species"));
    CHECK(set_error("species.99999999999999999999=1").pointer() == "/species/99999999999999999999");
    CHECK(set_error("species.-1.diameter=1").pointer() == "/species/-1");
    CHECK(set_error("species.01.diameter=1").pointer() == "/species/01");
    CHECK(set_error("species.x.diameter=1").pointer() == "/species/x");
    CHECK_THAT(set_error("list.0=1").what(), Catch::Contains("none, the array is empty"));
    CHECK(set_error("drum.diameter.x=1").pointer() == "/drum/diameter");
    CHECK(set_error("drum.diameter.x.y=1").pointer() == "/drum/diameter");
}

TEST_CASE("scene --set: a value nested too deep or with a repeated key is refused", "[unit]") {
    const auto deep =
        set_error("drum.diameter=" + std::string(100000, '[') + std::string(100000, ']'));
    CHECK(deep.pointer() == "/drum/diameter");
    CHECK_THAT(deep.what(), Catch::Contains("--set drum.diameter: JSON nested 100000 levels"));
    const auto dup = set_error(R"(drum={"diameter": 1, "diameter": 2})");
    CHECK(dup.pointer() == "/drum/diameter");
    CHECK_THAT(dup.what(), Catch::Contains("--set drum: duplicate key \"diameter\""));
    // a value that is not JSON is still taken as a string
    json doc = json::parse(R"({"a": {"b": 1}})");
    SceneLoader::apply_override(doc, "a.b", "[1, 2");
    CHECK(doc["a"]["b"] == "[1, 2");
}

TEST_CASE("a scene file nested 100000 deep is refused without a crash", "[unit]") {
    const auto path = write_temp("deep.json", std::string(100000, '[') + std::string(100000, ']'));
    const auto e = config_error([&] { (void)SceneLoader::load_file(path); });
    CHECK(e.pointer().empty());
    CHECK_THAT(e.what(), Catch::StartsWith(path.string() + ": JSON nested 100000 levels deep") &&
                             Catch::Contains("allowed: at most 64 levels"));
}

TEST_CASE("a scene file with a repeated key is refused at the key", "[unit]") {
    const auto path = drumbeat::test::source_dir() / "tests/scenes/bad/duplicate-key.json";
    const auto e = config_error([&] { (void)SceneLoader::load_file(path); });
    CHECK(e.pointer() == "/drum/diameter");
    CHECK_THAT(e.what(), Catch::Contains(path.string() + ": duplicate key \"diameter\""));
}

TEST_CASE("a time step that needs more than 1e12 steps is refused at time.step", "[unit]") {
    for (const char* step : {"1e-13", "1e-21", "1e-24", "1e-300"}) {
        INFO(step);
        const auto e = figures_error({std::string("time.step=") + step});
        CHECK(e.pointer() == "/time/step");
        CHECK_THAT(e.what(), Catch::Contains("for time.duration = 0.2 s") &&
                                 Catch::Contains("allowed: at most 1e+12 steps, i.e. time.step "
                                                 ">= 2e-13 s"));
    }
    // exactly 1e12 steps is allowed; the settle time (0.1 s) needs fewer
    const SceneFigures ok(SceneLoader::load_file(tiny(), {"time.step=2e-13"}));
    CHECK(ok.steps_for_duration() >= SceneFigures::kMaxSteps - 1);
    CHECK(ok.steps_for_duration() <= SceneFigures::kMaxSteps);
    CHECK(ok.steps_for_settling() >= SceneFigures::kMaxSteps / 2 - 1);
    CHECK(ok.steps_for_settling() <= SceneFigures::kMaxSteps / 2);
    // a longer settle time than duration is the one that counts
    const auto settle = figures_error({"time.step=2e-13", "time.settle_time=0.3"});
    CHECK(settle.pointer() == "/time/step");
    CHECK_THAT(settle.what(), Catch::Contains("for time.settle_time = 0.3 s"));
}

TEST_CASE("a duration or settle time of 1e300 s is refused at that key", "[unit]") {
    const auto d = figures_error({"time.duration=1e300"});
    CHECK(d.pointer() == "/time/duration");
    CHECK_THAT(d.what(), Catch::Contains("time.duration = 1e+300 s needs 7.787e+304 steps") &&
                             Catch::Contains("allowed: at most 1e+12 steps, i.e. "
                                             "time.duration <= 1.284e+07 s"));
    CHECK(figures_error({"time.settle_time=1e300"}).pointer() == "/time/settle_time");
    // with an explicit step the time is still blamed when the default step overflows as well
    CHECK(figures_error({"time.step=1e-5", "time.duration=1e300"}).pointer() == "/time/duration");
}

TEST_CASE("a scene of more than 1e8 particles is refused before anything is allocated", "[unit]") {
    for (const char* d : {"1e-5", "1e-300", "5e-324"}) {
        INFO(d);
        const auto e = figures_error({std::string("species.0.diameter=") + d});
        CHECK(e.pointer() == "/species/0/diameter");
        CHECK_THAT(e.what(), Catch::Contains("species \"abrasive\"") &&
                                 Catch::Contains("allowed: at most 100000000 particles in a "
                                                 "scene, i.e. a diameter >= 7.11e-05 m"));
    }
    CHECK_THAT(figures_error({"species.0.diameter=1e-5"}).what(),
               Catch::Contains("gives 3.6e+10 particles"));
    const auto drum = figures_error({"drum.diameter=1e6"});
    CHECK(drum.pointer() == "/species/0/diameter");
    CHECK_THAT(drum.what(), Catch::Contains("1.667e+16 particles"));
    // just under the limit per species but over it in all
    const auto total = figures_error({"species.0.diameter=8e-5", "species.1.diameter=8e-5"});
    CHECK(total.pointer() == "/composition/fill_fraction");
    CHECK_THAT(total.what(), Catch::Contains("allowed: at most 100000000 particles"));
}

TEST_CASE("the memory check names the estimate and the machine's memory", "[unit]") {
    const SceneFigures f(SceneLoader::load_file(tiny()));
    CHECK(f.estimated_run_bytes() ==
          static_cast<double>(f.total_count()) * SceneFigures::kRunBytesPerParticle);
    CHECK_NOTHROW(f.check_memory(f.estimated_run_bytes()));
    const auto e = config_error([&] { f.check_memory(f.estimated_run_bytes() - 1); });
    CHECK(e.pointer() == "/composition/fill_fraction");
    CHECK_THAT(e.what(),
               Catch::Contains(std::to_string(f.total_count()) + " particles need") &&
                   Catch::Contains("allowed: at most " + std::to_string(f.total_count() - 1) +
                                   " particles here"));
}

TEST_CASE("load_file keeps the scene file's text as given", "[unit]") {
    const auto path = write_temp("spaced.json", file_text(tiny()) + "\n\n  \n");
    const Scene s = SceneLoader::load_file(path, {"drum.speed_rpm=55"});
    CHECK(s.source_text == file_text(path));
    CHECK(s.source["drum"]["speed_rpm"] == 55);
    CHECK(SceneLoader::parse(json::parse(file_text(tiny())), "x.json").source_text.empty());
}

TEST_CASE("scene --set: a value that is neither JSON nor UTF-8 is refused at the key", "[unit]") {
    const auto e = set_error("drum.diameter=\xcd\x50\xcd");
    CHECK(e.pointer() == "/drum/diameter");
    CHECK_THAT(e.what(), Catch::Contains("neither JSON nor valid UTF-8 text"));
    // 1e309 is not a JSON number a double can hold: taken as a string, refused by the load
    const auto e309 =
        config_error([] { (void)SceneLoader::load_file(tiny(), {"drum.diameter=1e309"}); });
    CHECK(e309.pointer() == "/drum/diameter");
    CHECK_THAT(e309.what(), Catch::Contains("expected a number, got string \"1e309\""));
}

TEST_CASE("a key with a control character still gives a one-line message", "[unit]") {
    const auto path = write_temp(
        "newline-key.json", "{\"schema_version\": 1, \"line\\nbreak\": 1, \"line\\nbreak\": 2}");
    const auto dup = config_error([&] { (void)SceneLoader::load_file(path); });
    CHECK(dup.pointer() == "/line\\nbreak");
    json doc = SceneLoader::parse_text(file_text(tiny()), "tiny.json");
    doc["drum"]["tab\there"] = 1;
    const auto unknown = config_error([&] { (void)SceneLoader::parse(doc, "tiny.json"); });
    CHECK(unknown.pointer() == "/drum/tab\\there");
    CHECK_THAT(unknown.what(), Catch::Contains("unknown key \"tab\\there\""));
}
