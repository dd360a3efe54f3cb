// Deterministic fuzzing of the scene parser: the shipped scenes (scenes/*.json,
// tests/scenes/*.json) mutated with a fixed seed (byte flips, truncations, deep nesting, huge and
// tiny numbers, duplicate keys, wrong types, dropped and spliced values; fuzz_mutator.hpp), read as
// a scene file and as `--set` overrides, then handed to SceneFigures as drumbeat-sim does. Every
// input must load or throw ConfigError — no other exception, no crash (build with
// -fsanitize=address,undefined to check for UB too). CI runs a bounded count; a developer runs more
// by hand:
//   DRUMBEAT_FUZZ_ITERATIONS=200000 build/bin/drumbeat_schema_tests "[fuzz]"
// A failing input is written to the test's temporary directory and named in the failure.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/scene_figures.hpp"
#include "drumbeat/schema/scene_loader.hpp"
#include "fuzz_mutator.hpp"
#include "test_paths.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using drumbeat::ConfigError;
using drumbeat::schema::Scene;
using drumbeat::schema::SceneFigures;
using drumbeat::schema::SceneLoader;
using drumbeat::test::FuzzMutator;

namespace {

struct Seed {
    std::string name;
    std::string text;
};

std::vector<Seed> seed_corpus() {
    std::vector<Seed> out;
    for (const char* dir : {"scenes", "tests/scenes"}) {
        for (const auto& entry :
             std::filesystem::directory_iterator(drumbeat::test::source_dir() / dir)) {
            if (entry.is_regular_file() && entry.path().extension() == ".json") {
                std::ifstream in(entry.path(), std::ios::binary);
                out.push_back(
                    {entry.path().filename().string(), {std::istreambuf_iterator<char>(in), {}}});
            }
        }
    }
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
    return out;
}

/// Keys a user might `--set`, some of them not in the format.
const std::vector<std::string> kKeys = {"time.step",
                                        "time.duration",
                                        "time.settle_time",
                                        "time.step_fraction",
                                        "drum.diameter",
                                        "drum.length",
                                        "drum.speed_rpm",
                                        "species.0.diameter",
                                        "species.1.diameter",
                                        "species.99999999999999999999.diameter",
                                        "composition",
                                        "composition.fill_fraction",
                                        "materials",
                                        "interactions.0.pair",
                                        "seed",
                                        "gravity",
                                        "output.frame_interval",
                                        "contact.rolling_model",
                                        "/species/0",
                                        "particles.0.position",
                                        "",
                                        "species.-1.name",
                                        "a.b.c"};

/// What drumbeat-sim does with a scene text and its overrides, up to the run's allocations.
void load_like_the_cli(const std::string& text, const std::vector<std::string>& overrides) {
    nlohmann::json doc = SceneLoader::parse_text(text, "fuzz.json");
    for (const auto& o : overrides) {
        SceneLoader::apply_assignment(doc, o);
    }
    const Scene scene = SceneLoader::parse(doc, "fuzz.json");
    (void)scene.source.dump(); // as Simulation::run_meta stores it
    const SceneFigures figures(scene);
    figures.check_memory(64.0 * 1024 * 1024 * 1024);
}

} // namespace

TEST_CASE("scene fuzz: mutated scenes load or throw ConfigError, nothing else",
          "[integration][fuzz]") {
    const std::vector<Seed> corpus = seed_corpus();
    REQUIRE(corpus.size() >= 9);
    const std::size_t iterations = drumbeat::test::fuzz_iterations(3000);
    FuzzMutator m(0x5CE4E5EEDull);
    std::size_t loaded = 0;
    std::size_t refused = 0;
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < iterations; ++k) {
        const Seed& seed = corpus[m.pick(0, corpus.size() - 1)];
        const bool mutate_file = m.pick(0, 3) != 0;
        const std::string text = mutate_file ? m.mutate(seed.text, 2) : seed.text;
        std::vector<std::string> overrides;
        if (!mutate_file || m.pick(0, 3) == 0) {
            const std::size_t n = m.pick(1, 3);
            for (std::size_t j = 0; j < n; ++j) {
                // the value: a mutated piece of JSON, often far from what the key takes
                const std::string value =
                    m.mutate(m.pick(0, 1) ? std::string("0.01") : std::string(R"({"x": [1]})"));
                overrides.push_back(kKeys[m.pick(0, kKeys.size() - 1)] + "=" + value);
            }
        }
        std::string failure;
        try {
            load_like_the_cli(text, overrides);
            ++loaded;
        } catch (const ConfigError& e) {
            const std::string what = e.what();
            if (what.find('\n') != std::string::npos ||
                what.find("json.exception") != std::string::npos) {
                failure = "ConfigError with a bad message: " + what;
            }
            ++refused;
        } catch (const std::exception& e) {
            failure = std::string("unexpected exception: ") + e.what();
        } catch (...) {
            failure = "unexpected non-std exception";
        }
        if (!failure.empty()) {
            const auto dir = drumbeat::test::fresh_temp_dir("scene-fuzz");
            std::ofstream(dir / "input.json", std::ios::binary) << text;
            std::ofstream overrides_file(dir / "overrides.txt", std::ios::binary);
            for (const auto& o : overrides) {
                overrides_file << o << "\n";
            }
            FAIL("iteration " << k << " (from " << seed.name << "): " << failure.substr(0, 300)
                              << "; input in " << dir.string());
        }
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    WARN("scene fuzz: " << iterations << " inputs in " << wall << " s: " << loaded << " loaded, "
                        << refused << " refused");
    CHECK(loaded + refused == iterations);
    CHECK(refused > 0);
    CHECK(loaded > 0); // the mutations are not all fatal: some reach the figures
}
