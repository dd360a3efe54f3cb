// schema::H5TreeWriter (the analyzer's HDF5 result files): what it writes, read back through the
// raw C API, and its failures.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/h5_tree_writer.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <hdf5.h>
#include <string>
#include <vector>

using namespace drumbeat;

namespace {

/// The datatype class, size and sign of the attribute `name` of `object`.
struct TypeInfo {
    H5T_class_t cls;
    std::size_t size;
    H5T_sign_t sign;
};
TypeInfo attr_type(hid_t file, const char* object, const char* name) {
    const hid_t attr = H5Aopen_by_name(file, object, name, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(attr >= 0);
    const hid_t type = H5Aget_type(attr);
    const TypeInfo t{H5Tget_class(type), H5Tget_size(type),
                     H5Tget_class(type) == H5T_INTEGER ? H5Tget_sign(type) : H5T_SGN_ERROR};
    H5Tclose(type);
    H5Aclose(attr);
    return t;
}

template <typename T>
T attr_value(hid_t file, const char* object, const char* name, hid_t mem) {
    const hid_t attr = H5Aopen_by_name(file, object, name, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(attr >= 0);
    T v{};
    REQUIRE(H5Aread(attr, mem, &v) >= 0);
    H5Aclose(attr);
    return v;
}

std::string attr_text(hid_t file, const char* object, const char* name) {
    const hid_t attr = H5Aopen_by_name(file, object, name, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(attr >= 0);
    const hid_t type = H5Aget_type(attr);
    std::string v(H5Tget_size(type), '\0');
    REQUIRE(H5Aread(attr, type, v.data()) >= 0);
    H5Tclose(type);
    H5Aclose(attr);
    return v;
}

} // namespace

TEST_CASE("H5TreeWriter writes groups, typed attributes and datasets", "[unit]") {
    const auto dir = test::fresh_temp_dir("h5-tree");
    const auto path = dir / "out.h5";
    {
        schema::H5TreeWriter out(path);
        out.attribute("/", "run_id", std::string("c0ffee"));
        out.attribute("/", "empty", std::string());
        out.attribute<std::uint8_t>("/", "complete", 1);
        out.group("/rrte");
        out.group("/rrte/000");
        out.attribute<std::int32_t>("/rrte/000", "n", -7);
        out.attribute<std::int64_t>("/rrte/000", "big", -(std::int64_t{1} << 40));
        out.attribute<std::uint64_t>("/rrte/000", "events", std::uint64_t{1} << 63);
        out.attribute<double>("/rrte/000", "t0", 0.25);
        out.dataset<double>("/rrte/000/map", {2, 3}, {1, 2, 3, 4, 5, 6});
        out.dataset<std::uint64_t>("/rrte/000/counts", {3}, {7, 8, 9});
        out.dataset<double>("/rrte/000/none", {0}, {});
        out.strings("/names", {"a", "abrasive-media", ""});
        CHECK_FALSE(std::filesystem::exists(path)); // nothing on disk before save()
        out.save();
    }
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(f >= 0);
    CHECK(attr_text(f, "/", "run_id") == "c0ffee");
    CHECK(attr_text(f, "/", "empty") == std::string(1, '\0'));
    const auto u8 = attr_type(f, "/", "complete");
    CHECK((u8.cls == H5T_INTEGER && u8.size == 1 && u8.sign == H5T_SGN_NONE));
    CHECK(attr_value<std::uint8_t>(f, "/", "complete", H5T_NATIVE_UINT8) == 1);
    const auto i4 = attr_type(f, "/rrte/000", "n");
    CHECK((i4.cls == H5T_INTEGER && i4.size == 4 && i4.sign == H5T_SGN_2));
    CHECK(attr_value<std::int32_t>(f, "/rrte/000", "n", H5T_NATIVE_INT32) == -7);
    CHECK(attr_value<std::int64_t>(f, "/rrte/000", "big", H5T_NATIVE_INT64) ==
          -(std::int64_t{1} << 40));
    const auto u64 = attr_type(f, "/rrte/000", "events");
    CHECK((u64.cls == H5T_INTEGER && u64.size == 8 && u64.sign == H5T_SGN_NONE));
    CHECK(attr_value<std::uint64_t>(f, "/rrte/000", "events", H5T_NATIVE_UINT64) == std::uint64_t{1}
                                                                                        << 63);
    const auto f8 = attr_type(f, "/rrte/000", "t0");
    CHECK((f8.cls == H5T_FLOAT && f8.size == 8));
    CHECK(attr_value<double>(f, "/rrte/000", "t0", H5T_NATIVE_DOUBLE) == 0.25);

    const hid_t map = H5Dopen2(f, "/rrte/000/map", H5P_DEFAULT);
    REQUIRE(map >= 0);
    const hid_t space = H5Dget_space(map);
    hsize_t dims[2] = {0, 0};
    REQUIRE(H5Sget_simple_extent_ndims(space) == 2);
    H5Sget_simple_extent_dims(space, dims, nullptr);
    CHECK(dims[0] == 2);
    CHECK(dims[1] == 3);
    std::vector<double> values(6);
    REQUIRE(H5Dread(map, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0);
    CHECK(values == std::vector<double>{1, 2, 3, 4, 5, 6});
    H5Sclose(space);
    H5Dclose(map);

    const hid_t counts = H5Dopen2(f, "/rrte/000/counts", H5P_DEFAULT);
    REQUIRE(counts >= 0);
    std::vector<std::uint64_t> c(3);
    REQUIRE(H5Dread(counts, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.data()) >= 0);
    CHECK(c == std::vector<std::uint64_t>{7, 8, 9});
    H5Dclose(counts);

    const hid_t names = H5Dopen2(f, "/names", H5P_DEFAULT);
    REQUIRE(names >= 0);
    const hid_t type = H5Dget_type(names);
    REQUIRE(H5Tget_size(type) == 14); // the longest value
    std::string text(3 * 14, '\0');
    REQUIRE(H5Dread(names, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()) >= 0);
    CHECK(text.substr(0, 14) == std::string("a") + std::string(13, '\0'));
    CHECK(text.substr(14, 14) == "abrasive-media");
    CHECK(text.substr(28, 14) == std::string(14, '\0'));
    H5Tclose(type);
    H5Dclose(names);
    H5Fclose(f);
    std::filesystem::remove_all(dir);
}

TEST_CASE("H5TreeWriter failures name the file and the object", "[unit]") {
    const auto dir = test::fresh_temp_dir("h5-tree-bad");
    schema::H5TreeWriter out(dir / "out.h5");
    // A child of a group that does not exist; an attribute on nothing; a shape that does not
    // match the data.
    CHECK_THROWS_AS(out.group("/no/such"), IoError);
    CHECK_THROWS_WITH(out.attribute<double>("/missing", "x", 1.0),
                      Catch::Contains("/missing") && Catch::Contains("out.h5"));
    CHECK_THROWS_AS(out.dataset<double>("/d", {2, 2}, {1, 2, 3}), InternalError);
    // save() to a folder that is not there: IoError naming the path.
    schema::H5TreeWriter lost("/nonexistent-dir/out.h5");
    CHECK_THROWS_WITH(lost.save(), Catch::Contains("/nonexistent-dir/out.h5"));
    std::filesystem::remove_all(dir);
}
