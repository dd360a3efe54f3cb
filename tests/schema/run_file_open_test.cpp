// Run files that HDF5 cannot open, refused in one line that names the file, says why and what
// the user can do: one another process holds HDF5's file lock on (a live run writing it; HDF5
// says only "unable to lock file, errno = 11"), one cut short, one lacking part of the layout. The
// lock is taken here with flock() on a second open file description, which conflicts as another
// process's would.
#include "drumbeat/schema/checkpoint.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_repack.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "drumbeat/schema/run_provenance.hpp"
#include "run_meta_builder.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <fcntl.h>
#include <fmt/format.h>
#include <functional>
#include <hdf5.h>
#include <sys/file.h>
#include <unistd.h>

using namespace drumbeat::schema;
using Catch::Matchers::Contains;

namespace {

std::filesystem::path write_tiny(const std::string& name) {
    const auto path = drumbeat::test::fresh_temp_dir(name) / "run.h5";
    const auto meta = drumbeat::test::RunMetaBuilder()
                          .run_id("ab01")
                          .species({{"media", "media", "steel", 0.01, 7800.0}})
                          .particles({0, 0})
                          .build();
    auto writer = RunFileWriter::create(path, meta);
    EventBatch batch;
    CollisionEvent e{};
    e.time = 0.1;
    e.energy_normal = 1e-6f;
    batch.events = {e};
    writer.append_events(batch);
    writer.close();
    return path;
}

/// Holds flock(kind) on `path` for its lifetime, as HDF5 does in the process that has it open.
class HeldLock {
public:
    HeldLock(const std::filesystem::path& path, int kind)
        : m_fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC)) {
        REQUIRE(m_fd >= 0);
        REQUIRE(::flock(m_fd, kind | LOCK_NB) == 0);
    }
    ~HeldLock() { ::close(m_fd); }
    HeldLock(const HeldLock&) = delete;
    HeldLock& operator=(const HeldLock&) = delete;

private:
    int m_fd;
};

std::string refusal(const std::function<void()>& open) {
    try {
        open();
    } catch (const drumbeat::IoError& e) {
        return e.what();
    }
    FAIL("no IoError");
    return {};
}

} // namespace

TEST_CASE("A run file being written elsewhere is refused naming the file and what to do",
          "[unit]") {
    const auto path = write_tiny("locked");
    const auto out = path.parent_path() / "copy.h5";
    HeldLock writer(path, LOCK_EX);
    const std::vector<std::pair<const char*, std::function<void()>>> opens{
        {"reader", [&] { (void)RunFileReader::open(path); }},
        {"checkpoints", [&] { (void)read_checkpoints(path); }},
        {"provenance", [&] { (void)read_import_provenance(path); }},
        {"repack", [&] { repack_run_file(path, out, Compression::none); }},
    };
    for (const auto& [name, open] : opens) {
        INFO(name);
        const std::string what = refusal(open);
        CHECK_THAT(what,
                   Contains(path.string()) && Contains("is open for writing in another process") &&
                       Contains("a run in progress") && Contains("HDF5_USE_FILE_LOCKING=FALSE"));
        CHECK_THAT(what, !Contains("errno") && !Contains("\n"));
    }
}

TEST_CASE("A run file a reader holds still opens for reading, not for changing", "[unit]") {
    const auto path = write_tiny("shared");
    HeldLock reader(path, LOCK_SH);
    CHECK(RunFileReader::open(path).event_count() == 1);
    const std::string what = refusal([&] { write_import_provenance(path, "{}"); });
    CHECK_THAT(what, Contains(path.string()) && Contains("is open in another process") &&
                         Contains("or a reader"));
}

TEST_CASE("A truncated run file is refused naming its size and the size it should have", "[unit]") {
    const auto path = write_tiny("truncated");
    const auto whole = std::filesystem::file_size(path);
    const auto cut = whole / 2;
    std::filesystem::resize_file(path, cut);
    const std::string what = refusal([&] { (void)RunFileReader::open(path); });
    CHECK_THAT(what, Contains(path.string()) && Contains("is truncated") &&
                         Contains(fmt::format("it has {} bytes", cut)) &&
                         Contains(fmt::format("records {}", whole)));
}

TEST_CASE("A run file without a group or a column of the layout is refused naming it", "[unit]") {
    // HDF5 said only "dataset open/create failed (...): object 'position' doesn't exist".
    for (const auto& [link, words] :
         {std::pair{"/ledger", "group '/ledger' is missing"},
          std::pair{"/frames/position", "/frames: dataset 'position' is missing"},
          std::pair{"/events/index_time", "/events: dataset 'index_time' is missing"}}) {
        INFO(link);
        const auto path = write_tiny("missing");
        const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
        REQUIRE(file >= 0);
        REQUIRE(H5Ldelete(file, link, H5P_DEFAULT) >= 0);
        REQUIRE(H5Fclose(file) >= 0);
        try {
            (void)RunFileReader::open(path);
            FAIL("no exception");
        } catch (const drumbeat::SchemaMismatch& e) {
            CHECK_THAT(e.what(), Contains(path.string()) && Contains(words) &&
                                     Contains("docs/HDF5_LAYOUT.md"));
        }
    }
}
