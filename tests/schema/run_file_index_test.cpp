// A run file's chunk indexes exist from create() on (docs/HDF5_LAYOUT.md "Created whole"). A
// chunked dataset's header holds the address of its chunk index; HDF5 creates the index at the
// first chunk written, so without it the writer's first flush writes a header with a new index
// address, the index node and the superblock's end of allocation as separate writes, and a kill
// between them leaves a dataset that does not open ("addr overflow"). The address is read with
// h5debug (hdf5-tools, installed by tools/install-deps): the library has no public call for it.
#include "../recorder/synthetic_run.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "test_paths.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <hdf5.h>
#include <string>
#include <vector>

using namespace drumbeat;
using namespace drumbeat::schema;

namespace {

/// The chunked datasets of `group` in `file`: their paths.
std::vector<std::string> chunked_datasets(hid_t file, const std::string& group) {
    std::vector<std::string> out;
    const hid_t g = H5Gopen2(file, group.c_str(), H5P_DEFAULT);
    REQUIRE(g >= 0);
    hsize_t n = 0;
    H5Gget_num_objs(g, &n);
    for (hsize_t k = 0; k < n; ++k) {
        std::array<char, 256> name{};
        H5Gget_objname_by_idx(g, k, name.data(), name.size());
        const std::string path = group + "/" + name.data();
        const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
        if (d < 0) {
            continue; // not a dataset
        }
        const hid_t dcpl = H5Dget_create_plist(d);
        if (H5Pget_layout(dcpl) == H5D_CHUNKED) {
            out.push_back(path);
        }
        H5Pclose(dcpl);
        H5Dclose(d);
    }
    H5Gclose(g);
    return out;
}

/// The "Index address:" line h5debug prints for the object header at `address`.
std::string index_address(const std::filesystem::path& file, haddr_t address) {
    const std::string command =
        "h5debug '" + file.string() + "' " + std::to_string(address) + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    REQUIRE(pipe != nullptr);
    std::string line;
    std::string found;
    std::array<char, 512> buffer{};
    while (fgets(buffer.data(), static_cast<int>(buffer.size()), pipe) != nullptr) {
        line = buffer.data();
        if (const auto at = line.find("Index address:"); at != std::string::npos) {
            found = line.substr(at + 14);
            found.erase(0, found.find_first_not_of(" \t"));
            found.erase(found.find_last_not_of(" \t\n") + 1);
        }
    }
    REQUIRE(pclose(pipe) == 0);
    return found;
}

} // namespace

TEST_CASE("Run file created with every column's chunk index before the first flush", "[unit]") {
    const auto dir = test::fresh_temp_dir("index_at_create");
    const auto path = dir / "run.h5";
    const auto copy = dir / "created.h5";
    auto writer = RunFileWriter::create(path, test::synthetic_meta(5, 16));
    // What a kill right after create leaves (the sec2 driver buffers nothing).
    std::filesystem::copy_file(path, copy);
    const hid_t file = H5Fopen(copy.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(file >= 0);
    std::size_t checked = 0;
    for (const char* group : {"/events", "/frames", "/ledger"}) {
        for (const std::string& name : chunked_datasets(file, group)) {
            const hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
            H5O_info_t info{};
            REQUIRE(H5Oget_info2(d, &info, H5O_INFO_BASIC) >= 0);
            H5Dclose(d);
            const std::string address = index_address(copy, info.addr);
            INFO(name << ": index address " << address);
            REQUIRE_FALSE(address.empty());
            CHECK(address != "18446744073709551615"); // HADDR_UNDEF: no index yet
            ++checked;
        }
    }
    H5Fclose(file);
    CHECK(checked >= 14); // 9 event columns, 2 index columns, 3 frame columns, the ledger's
    // The one-row chunk each index was made with is given back: the file holds the layout
    // (about 21 kB) and one empty index node per column (about 3.1 kB each), no chunk (the
    // smallest, 65,536 one-byte rows of /events/pair, is 64 KiB).
    CHECK(std::filesystem::file_size(copy) < 24 * 1024 + checked * 4 * 1024);
}
