// /meta/scene_source: the scene file's text as given travels from the scene through RunMeta into
// the run file and the stream's hello JSON, byte for byte, next to the re-serialised /meta/scene.
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "drumbeat/schema/run_meta_json.hpp"
#include "drumbeat/schema/version.hpp"
#include "run_meta_builder.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <string>

using namespace drumbeat::schema;

namespace {

RunMeta meta_with_source(std::string source) {
    return drumbeat::test::RunMetaBuilder()
        .current_schema()
        .run_id("00112233445566778899aabbccddeeff")
        .scene_json(R"({"drum":{"diameter":0.3},"name":"src"})")
        .scene_source(std::move(source))
        .drum(0.3, 0.1)
        .speed(0.0)
        .intervals(0.05, 0.01)
        .species({{"media", "media", "steel", 0.01, 7800.0}})
        .particles({0})
        .build();
}

const std::string kGiven =
    "{\n  // not re-serialised\n  \"name\": \"src\",  \"drum\": {\"diameter\": "
    "3.0e-1}\n}\n\t\n";

} // namespace

TEST_CASE("scene_source is stored in the run file byte for byte", "[unit]") {
    const auto path = drumbeat::test::fresh_temp_dir("scene-source") / "run.h5";
    {
        auto writer = RunFileWriter::create(path, meta_with_source(kGiven));
        writer.close();
    }
    const auto reader = RunFileReader::open(path);
    CHECK(reader.meta().scene_source == kGiven);
    CHECK(reader.meta().scene_json == R"({"drum":{"diameter":0.3},"name":"src"})");
}

TEST_CASE("scene_source travels in the hello JSON and may be absent", "[unit]") {
    nlohmann::json j = run_meta_to_json(meta_with_source(kGiven));
    CHECK(j.at("scene_source") == kGiven);
    CHECK(run_meta_from_json(j).scene_source == kGiven);
    j.erase("scene_source"); // a sender of an older build
    CHECK(run_meta_from_json(j).scene_source.empty());
}
