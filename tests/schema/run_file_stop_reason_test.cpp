// /meta stop_reason (docs/HDF5_LAYOUT.md): why a run did not finish, read back through the raw C
// API (h5py and h5dump see the same attribute).
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_repack.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "run_meta_builder.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <hdf5.h>
#include <optional>
#include <string>

using namespace drumbeat::schema;

namespace {

/// The string attribute /meta/NAME, or nothing when it is absent.
std::optional<std::string> meta_string(const std::filesystem::path& path, const char* name) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(file >= 0);
    const hid_t meta = H5Gopen2(file, "/meta", H5P_DEFAULT);
    REQUIRE(meta >= 0);
    std::optional<std::string> out;
    if (H5Aexists(meta, name) > 0) {
        const hid_t attr = H5Aopen(meta, name, H5P_DEFAULT);
        const hid_t type = H5Aget_type(attr);
        REQUIRE(H5Tget_class(type) == H5T_STRING);
        std::string value(H5Tget_size(type), '\0');
        const hid_t mem = H5Tcopy(type);
        REQUIRE(H5Aread(attr, mem, value.data()) >= 0);
        value.resize(value.find('\0') == std::string::npos ? value.size() : value.find('\0'));
        out = value;
        H5Tclose(mem);
        H5Tclose(type);
        H5Aclose(attr);
    }
    H5Gclose(meta);
    H5Fclose(file);
    return out;
}

RunMeta small_meta() {
    return drumbeat::test::RunMetaBuilder()
        .run_id("stop-reason")
        .species({{"media", "media", "steel", 0.01, 7800.0}})
        .build();
}

} // namespace

TEST_CASE("Run file: set_stop_reason writes /meta stop_reason, a complete run has none", "[unit]") {
    const auto dir = drumbeat::test::fresh_temp_dir("stop-reason");
    {
        auto writer = RunFileWriter::create(dir / "stopped.h5", small_meta());
        writer.set_stop_reason("first");
        writer.set_stop_reason("stream tcp://127.0.0.1:5555 failed: the receiver closed");
        writer.flush();
    } // destroyed without close(): complete = 0
    CHECK(meta_string(dir / "stopped.h5", "stop_reason") ==
          "stream tcp://127.0.0.1:5555 failed: the receiver closed");
    CHECK_FALSE(RunFileReader::open(dir / "stopped.h5").complete());
    {
        auto writer = RunFileWriter::create(dir / "long.h5", small_meta());
        writer.set_stop_reason(std::string(100000, 'x')); // kept to 4,096 bytes
    }
    CHECK(meta_string(dir / "long.h5", "stop_reason")->size() == 4096);
    {
        auto writer = RunFileWriter::create(dir / "done.h5", small_meta());
        writer.close();
    }
    CHECK_FALSE(meta_string(dir / "done.h5", "stop_reason").has_value());
    std::filesystem::remove_all(dir);
}

TEST_CASE("Run file repack keeps /meta stop_reason", "[unit]") {
    const auto dir = drumbeat::test::fresh_temp_dir("stop-reason-repack");
    {
        auto writer = RunFileWriter::create(dir / "stopped.h5", small_meta());
        writer.set_stop_reason("engine stopped: wall-overlap guard");
        writer.flush();
    } // complete = 0
    {
        auto writer = RunFileWriter::create(dir / "done.h5", small_meta());
        writer.close();
    }
    repack_run_file(dir / "stopped.h5", dir / "stopped-copy.h5", Compression::none);
    repack_run_file(dir / "done.h5", dir / "done-copy.h5", Compression::none);
    CHECK(meta_string(dir / "stopped-copy.h5", "stop_reason") ==
          "engine stopped: wall-overlap guard");
    CHECK_FALSE(meta_string(dir / "done-copy.h5", "stop_reason").has_value());
    std::filesystem::remove_all(dir);
}
