// Sparse checkpoint arrays (checkpoint.hpp): in memory only the held rows; in the file the whole
// dataset with zeros in the other rows (as a dense array of the same values would be), written
// and read block by block; read back sparse by a mask array, or whole.
#include "drumbeat/schema/checkpoint.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "run_meta_builder.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <cstring>
#include <string>
#include <vector>

using namespace drumbeat::schema;

namespace {

constexpr std::uint64_t kRows = 200000; // 3 f8 a row: about 4.6 blocks of 1 MiB
constexpr std::uint64_t kCols = 3;

/// The value of row r, column c in checkpoint `k`.
double value(std::uint64_t r, std::uint64_t c, int k) {
    return 1.0 + static_cast<double>(r) + 0.25 * static_cast<double>(c) + 1000.0 * k;
}

/// Checkpoint k: "walls" sparse with rows `held`, "mask" (u1) marking them, "n" a scalar.
Checkpoint state(const std::vector<std::uint64_t>& held, int k) {
    Checkpoint cp;
    cp.time = 0.01 * k;
    CheckpointArray walls{"walls", CheckpointType::f64, kCols, {}, true, {}, kRows};
    walls.sparse = true;
    walls.total_rows = kRows;
    walls.held = held;
    for (const std::uint64_t r : held) {
        for (std::uint64_t c = 0; c < kCols; ++c) {
            const double v = value(r, c, k);
            const auto* b = reinterpret_cast<const std::uint8_t*>(&v);
            walls.bytes.insert(walls.bytes.end(), b, b + sizeof v);
        }
    }
    cp.arrays.push_back(std::move(walls));
    std::vector<std::uint8_t> mask(kRows, 0);
    for (const std::uint64_t r : held) {
        mask[r] = 4;
    }
    cp.put<std::uint8_t>("mask", mask);
    cp.put_value<std::uint64_t>("n", 7);
    return cp;
}

/// The dense values of checkpoint k with rows `held`.
std::vector<double> dense(const std::vector<std::uint64_t>& held, int k) {
    std::vector<double> out(kRows * kCols, 0.0);
    for (const std::uint64_t r : held) {
        for (std::uint64_t c = 0; c < kCols; ++c) {
            out[r * kCols + c] = value(r, c, k);
        }
    }
    return out;
}

} // namespace

TEST_CASE("Sparse checkpoint arrays: the file holds zeros between the held rows, read back "
          "sparse by a mask or whole",
          "[unit]") {
    // Rows at both ends, across a block boundary (43,690 rows of 24 B in 1 MiB) and alone.
    const std::vector<std::uint64_t> first = {0, 1, 43689, 43690, 100000, kRows - 1};
    const std::vector<std::uint64_t> later = {5, 43690, 150000};
    // In memory: dense() fills in the zeros; get<> reads it so.
    const Checkpoint in_memory = state(first, 1);
    CHECK(in_memory.arrays[0].rows() == kRows);
    CHECK(in_memory.get<double>("walls", kCols) == dense(first, 1));

    const auto dir = drumbeat::test::fresh_temp_dir("checkpoint-sparse");
    const auto path = dir / "run.h5";
    {
        RunFileWriterOptions o;
        o.compression = Compression::none;
        auto w = RunFileWriter::create(path,
                                       drumbeat::test::RunMetaBuilder()
                                           .run_id("sparse")
                                           .species({{"media", "media", "steel", 0.01, 7800.0}})
                                           .particles({0}, {0.005f})
                                           .build(),
                                       o);
        // 1 → slot 0, 2 → slot 1, 3 → slot 0 again: its datasets are rewritten in place, so
        // the rows held by 1 and not by 3 must come back as zeros.
        for (int k = 1; k <= 3; ++k) {
            Checkpoint cp = state(k == 3 ? later : first, k);
            w.write_checkpoint(cp);
        }
        w.close();
    }
    // Whole: the dense values, zeros in every row not held (checkpoint 1's rows included).
    const Checkpoint whole = read_checkpoint(path, 3);
    const CheckpointArray* walls = nullptr;
    for (const auto& a : whole.arrays) {
        walls = a.name == "walls" ? &a : walls;
    }
    REQUIRE(walls != nullptr);
    CHECK_FALSE(walls->sparse);
    CHECK(whole.get<double>("walls", kCols) == dense(later, 3));
    CHECK(read_checkpoint(path, 2).get<double>("walls", kCols) == dense(first, 2));

    // Sparse by the mask: the held rows alone, in order, with their values.
    const Checkpoint sparse = read_checkpoint(path, 3, {}, {{"walls", "mask"}});
    const CheckpointArray* s = nullptr;
    for (const auto& a : sparse.arrays) {
        s = a.name == "walls" ? &a : s;
    }
    REQUIRE(s != nullptr);
    CHECK(s->sparse);
    CHECK(s->total_rows == kRows);
    CHECK(s->held == later);
    CHECK(s->bytes.size() == later.size() * kCols * sizeof(double));
    double v = 0;
    std::memcpy(&v, s->bytes.data() + (1 * kCols + 2) * sizeof(double), sizeof v);
    CHECK(v == value(43690, 2, 3));
    CHECK(sparse.get<double>("walls", kCols) == dense(later, 3));
    CHECK(sparse.get_value<std::uint64_t>("n") == 7);
    // With only some arrays named, the mask named too; a mask that is absent: whole.
    const Checkpoint named = read_checkpoint(path, 2, {"walls", "mask"}, {{"walls", "mask"}});
    REQUIRE(named.arrays.size() == 2);
    CHECK(named.arrays[1].name == "walls");
    CHECK(named.arrays[1].held == first);
    const Checkpoint no_mask = read_checkpoint(path, 2, {}, {{"walls", "nothing"}});
    for (const auto& a : no_mask.arrays) {
        CHECK_FALSE(a.sparse);
    }
    CHECK(no_mask.get<double>("walls", kCols) == dense(first, 2));
}

// Deferred arrays (read_checkpoint's `deferred`): left in the file with their shape, then read by
// Checkpoint::read_rows whole or at the rows of a mask (a rank's region), across blocks. The
// expected values are the formula the file was written from.
TEST_CASE("Deferred checkpoint arrays: left in the file, read later whole or at some rows",
          "[unit]") {
    const auto dir = drumbeat::test::fresh_temp_dir("checkpoint-deferred");
    const auto path = dir / "run.h5";
    std::vector<std::uint64_t> all(kRows);
    for (std::uint64_t r = 0; r < kRows; ++r) {
        all[r] = r;
    }
    {
        RunFileWriterOptions o;
        o.compression = Compression::none;
        auto w = RunFileWriter::create(path,
                                       drumbeat::test::RunMetaBuilder()
                                           .run_id("deferred")
                                           .species({{"media", "media", "steel", 0.01, 7800.0}})
                                           .particles({0}, {0.005f})
                                           .build(),
                                       o);
        Checkpoint cp = state(all, 1); // every row held: a dense array of known values
        w.write_checkpoint(cp);
        w.close();
    }
    const Checkpoint cp =
        read_checkpoint(path, 1, {}, {}, [](const std::string& name) { return name == "walls"; });
    CHECK_FALSE(cp.arrays.empty()); // the others read
    for (const auto& a : cp.arrays) {
        CHECK(a.name != "walls");
    }
    CHECK(cp.has("walls"));
    const DeferredArray* d = cp.deferred_array("walls");
    REQUIRE(d != nullptr);
    CHECK(d->type == CheckpointType::f64);
    CHECK(d->cols == kCols);
    CHECK(d->rows == kRows);
    REQUIRE(cp.read_rows);
    // Whole.
    const CheckpointArray whole = cp.read_rows("walls", {});
    CHECK_FALSE(whole.sparse);
    CHECK(whole.rows() == kRows);
    std::vector<double> values(kRows * kCols);
    std::memcpy(values.data(), whole.bytes.data(), whole.bytes.size());
    CHECK(values == dense(all, 1));
    // Some rows: both ends, across a block boundary, one alone.
    const std::vector<std::uint64_t> rows = {0, 43689, 43690, 43691, 123456, kRows - 1};
    std::vector<std::uint8_t> mask(kRows, 0);
    for (const std::uint64_t r : rows) {
        mask[r] = 1;
    }
    const CheckpointArray some = cp.read_rows("walls", mask);
    CHECK(some.sparse);
    CHECK(some.held == rows);
    REQUIRE(some.bytes.size() == rows.size() * kCols * sizeof(double));
    for (std::size_t k = 0; k < rows.size(); ++k) {
        for (std::uint64_t c = 0; c < kCols; ++c) {
            double v = 0;
            std::memcpy(&v, some.bytes.data() + (k * kCols + c) * sizeof(double), sizeof v);
            CHECK(v == value(rows[k], c, 1));
        }
    }
    CHECK_THROWS_AS(cp.read_rows("absent", {}), drumbeat::SchemaMismatch);
}
