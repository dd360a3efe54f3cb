// repack_run_file: a run converted between compressions reads back bit for bit equal to what was
// written (the generator's rows, not the repack's own check), keeps chunking, counts and the
// complete flag, and refuses to overwrite its input.
#include "../recorder/synthetic_run.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_repack.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>

using namespace drumbeat;
using namespace drumbeat::schema;

namespace {

constexpr std::uint64_t kSeed = 23;
constexpr std::size_t kParticles = 30;
constexpr std::uint64_t kEvents = 5000;

std::uint64_t write_run(const std::filesystem::path& path, bool complete) {
    RunFileWriterOptions options;
    options.chunk_rows = 512;
    options.index_stride = 100;
    options.compression = Compression::none;
    auto writer = RunFileWriter::create(path, test::synthetic_meta(kSeed, kParticles), options);
    std::uint64_t frames = 0;
    for (std::uint64_t i = 0; i < kEvents; i += 1000) {
        const EventBatch b = test::synthetic_batch(kSeed, i, 1000, true, kParticles);
        writer.append_events(b);
        writer.append_frame(test::synthetic_frame(kSeed, frames, b.events.back().time, kParticles));
        writer.append_ledger(test::synthetic_ledger(kSeed, frames, b.events.back().time));
        ++frames;
    }
    if (complete) {
        writer.close(123.5);
    } else {
        writer.flush();
    }
    return frames;
}

void check_against_generator(const std::filesystem::path& path, std::uint64_t frames,
                             bool complete) {
    const auto r = RunFileReader::open(path);
    CHECK(r.complete() == complete);
    if (complete) {
        CHECK(r.end_time() == 123.5);
    }
    CHECK(r.chunk_rows() == 512);
    CHECK(r.index_stride() == 100);
    REQUIRE(r.event_count() == kEvents);
    EventBatch got;
    r.read_events(0, kEvents, event_columns::all, got);
    std::uint64_t bad = 0;
    for (std::uint64_t k = 0; k < kEvents; ++k) {
        bad += test::same_bits(got.events[k], test::synthetic_event(kSeed, k)) ? 0 : 1;
        bad += test::same_bits(got.ids[k], test::synthetic_ids(k, kParticles)) ? 0 : 1;
    }
    CHECK(bad == 0);
    REQUIRE(r.frame_count() == frames);
    const auto ledger = r.ledger();
    REQUIRE(ledger.size() == frames);
    for (std::uint64_t k = 0; k < frames; ++k) {
        const Frame f = r.read_frame(k);
        const Frame g = test::synthetic_frame(kSeed, k, f.time, kParticles);
        CHECK(f.position == g.position);
        CHECK(f.velocity == g.velocity);
        CHECK(test::same_bits(ledger[k], test::synthetic_ledger(kSeed, k, ledger[k].time)));
    }
}

} // namespace

TEST_CASE("Run file repack converts between compressions losslessly", "[unit]") {
    const auto name = GENERATE(from_range(compression_names()));
    const Compression c = *parse_compression(name);
    if (!compression_unavailable(c).empty()) {
        WARN("skipped, filter unavailable: " << compression_unavailable(c));
        return;
    }
    const bool complete = GENERATE(true, false);
    INFO("compression " << name << (complete ? ", complete" : ", incomplete"));
    const auto dir = test::fresh_temp_dir("repack-" + name);
    const auto raw = dir / "raw.h5";
    const std::uint64_t frames = write_run(raw, complete);
    const auto packed = dir / "packed.h5";
    const RepackResult r = repack_run_file(raw, packed, c);
    CHECK(r.events == kEvents);
    CHECK(r.frames == frames);
    CHECK(r.ledger_rows == frames);
    check_against_generator(packed, frames, complete);
    const auto back = dir / "back.h5";
    repack_run_file(packed, back, Compression::none); // and back
    check_against_generator(back, frames, complete);
    CHECK_FALSE(std::filesystem::exists(dir / "packed.h5.part"));
}

TEST_CASE("Run file repack refuses to write over its input", "[unit]") {
    const auto dir = test::fresh_temp_dir("repack-same");
    const auto raw = dir / "raw.h5";
    write_run(raw, true);
    CHECK_THROWS_AS(repack_run_file(raw, raw, Compression::lz4), ConfigError);
    CHECK_THROWS_AS(repack_run_file(raw, dir / "." / "raw.h5", Compression::lz4), ConfigError);
    check_against_generator(raw, kEvents / 1000, true);
}
