#pragma once
/// Corrupting a valid run file in place with the HDF5 C API, for the tests of what readers
/// refuse: one value of a 1-D dataset, a dataset cut short, a scalar /meta attribute.
#include <catch2/catch.hpp>
#include <filesystem>
#include <hdf5.h>
#include <string>

namespace drumbeat::test {

/// Overwrites row `row` of the 1-D dataset `name` with `value` (memory type `type`).
template <typename T>
void poke(const std::filesystem::path& path, const std::string& name, hsize_t row, T value,
          hid_t type) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(file >= 0);
    const hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t space = H5Dget_space(d);
    const hsize_t one = 1;
    REQUIRE(H5Sselect_hyperslab(space, H5S_SELECT_SET, &row, nullptr, &one, nullptr) >= 0);
    const hid_t mem = H5Screate_simple(1, &one, nullptr);
    REQUIRE(H5Dwrite(d, type, mem, space, H5P_DEFAULT, &value) >= 0);
    H5Sclose(mem);
    H5Sclose(space);
    H5Dclose(d);
    REQUIRE(H5Fclose(file) >= 0);
}

/// Cuts the dataset `name` to `rows` rows (its other dimensions kept).
inline void cut(const std::filesystem::path& path, const std::string& name, hsize_t rows) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(file >= 0);
    const hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t s = H5Dget_space(d);
    hsize_t dims[3] = {0, 0, 0};
    REQUIRE(H5Sget_simple_extent_dims(s, dims, nullptr) >= 1);
    H5Sclose(s);
    dims[0] = rows;
    REQUIRE(H5Dset_extent(d, dims) >= 0);
    H5Dclose(d);
    REQUIRE(H5Fclose(file) >= 0);
}

/// Rewrites the scalar /meta attribute `name` (memory type `type`).
template <typename T>
void set_meta(const std::filesystem::path& path, const std::string& name, T value, hid_t type) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(file >= 0);
    const hid_t meta = H5Gopen2(file, "/meta", H5P_DEFAULT);
    const hid_t attr = H5Aopen(meta, name.c_str(), H5P_DEFAULT);
    REQUIRE(attr >= 0);
    REQUIRE(H5Awrite(attr, type, &value) >= 0);
    H5Aclose(attr);
    H5Gclose(meta);
    REQUIRE(H5Fclose(file) >= 0);
}

/// Marks a run incomplete (/meta complete = 0), as a killed writer leaves it.
inline void mark_incomplete(const std::filesystem::path& path) {
    set_meta(path, "complete", std::uint8_t{0}, H5T_NATIVE_UINT8);
}

} // namespace drumbeat::test
