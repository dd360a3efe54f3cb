// drumbeat-analyze on corrupt and incomplete run files, on options past their caps and on an
// output that cannot be written whole (fork/exec through std::system, like cli_analyze_test).
// A corrupt file is refused with exit 2 and one line naming the dataset and the first bad row;
// an incomplete one is analysed with a warning and "complete": false in every result.
#include "cli_process.hpp"
#include "corrupt_runs.hpp"
#include "file_test_runs.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/wait.h>

using namespace drumbeat;
namespace fs = std::filesystem;

namespace {

using Result = test::CliResult;
using test::slurp;

const fs::path& dir() {
    static const auto d = test::shared_temp_dir("cli-corrupt");
    return d;
}

/// A fresh copy of the "known" run (file_test_runs.hpp) named `name`.
fs::path known_copy(const std::string& name) {
    static const auto original = [] {
        const auto p = dir() / "known.h5";
        test::write_known_run(p);
        return p;
    }();
    const auto p = dir() / (name + ".h5");
    fs::copy_file(original, p, fs::copy_options::overwrite_existing);
    return p;
}

/// Runs drumbeat-analyze with `args`; `prefix` goes before it in the shell (ulimit, trap).
Result analyze(const std::string& args, const std::string& prefix = "") {
    return test::run_analyze(dir(), args, prefix);
}

void expect_refused(const std::string& args, const std::string& word1, const std::string& word2) {
    const auto r = analyze(args);
    INFO(args << "\nstderr: " << r.err);
    CHECK(r.rc == 2);
    CHECK(r.err.rfind("drumbeat-analyze: error: ", 0) == 0);
    CHECK(r.err.find(word1) != std::string::npos);
    CHECK(r.err.find(word2) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.out.empty());
}

} // namespace

TEST_CASE("CLI refuses corrupt event contents, naming the dataset and the first bad row",
          "[integration]") {
    // Known run: rows 0-2999 at t < 0.2, the chosen events from row 3000 (t >= 0.2).
    struct Case {
        const char* name;
        std::function<void(const fs::path&)> corrupt;
        const char* dataset_row;
        const char* value;
        bool info_reads_it; ///< info reads time and pair, not energy
    };
    const std::vector<Case> cases{
        {"time-order",
         [](const fs::path& p) { test::poke(p, "/events/time", 3300, 0.25, H5T_NATIVE_DOUBLE); },
         "/events/time row 3300", "0.25", true},
        {"energy-negative",
         [](const fs::path& p) {
             test::poke(p, "/events/energy", 3100, -140.8f, H5T_NATIVE_FLOAT);
         },
         "/events/energy row 3100", "-140.8", false},
        {"energy-nan",
         [](const fs::path& p) {
             test::poke(p, "/events/energy", 3101, std::nanf(""), H5T_NATIVE_FLOAT);
         },
         "/events/energy row 3101", "nan", false},
        {"pair-range",
         [](const fs::path& p) {
             test::poke(p, "/events/pair", 3200, std::uint8_t{200}, H5T_NATIVE_UINT8);
         },
         "/events/pair row 3200", "200", true},
        {"pair-short", [](const fs::path& p) { test::cut(p, "/events/pair", 10); },
         "/events/pair has 10 rows", "complete with 6421 rows", true},
    };
    for (const auto& c : cases) {
        INFO(c.name);
        const auto run = known_copy(c.name).string();
        c.corrupt(run);
        expect_refused("rrte " + run, c.dataset_row, c.value);
        expect_refused("rrte " + run + " --window 0.2:0.6 --grid 20x20x5 --format csv",
                       c.dataset_row, c.value);
        expect_refused("spectrum " + run, c.dataset_row, c.value);
        expect_refused("timeseries " + run + " --width 0.2 --step 0.2", c.dataset_row, c.value);
        expect_refused("compare " + run + " --window 0:0.5 --window 0.5:1", c.dataset_row, c.value);
        if (c.info_reads_it) {
            expect_refused("info " + run, c.dataset_row, c.value);
        }
    }
}

TEST_CASE("CLI analyses of an incomplete run warn and say complete: false", "[integration]") {
    const auto complete = known_copy("complete").string();
    const auto killed = known_copy("killed").string();
    test::mark_incomplete(killed);
    const std::vector<std::string> commands{
        "info {}",
        "rrte {}",
        "rrte {} --grid 10 --grid 20",
        "si {}",
        "lacey {}",
        "spectrum {}",
        "spectrum {} --window 0:0.5 --window 0.5:1",
        "timeseries {} --width 0.5 --step 0.5",
        "repose {}",
        "compare {} --window 0:0.5 --window 0.5:1",
    };
    for (const auto& command : commands) {
        for (const bool done : {true, false}) {
            const std::string args = fmt::format(fmt::runtime(command), done ? complete : killed);
            const auto r = analyze(args);
            INFO(args << "\nstderr: " << r.err);
            REQUIRE(r.rc == 0);
            const auto j = nlohmann::json::parse(r.out);
            const auto check = [&](const nlohmann::json& result) {
                REQUIRE(result.contains("complete"));
                CHECK(result["complete"] == done);
            };
            if (j.is_array()) {
                REQUIRE(j.size() >= 2);
                for (const auto& result : j) {
                    check(result);
                }
            } else {
                check(j);
                if (j.contains("entries")) {
                    for (const auto& e : j["entries"]) {
                        check(e);
                    }
                }
            }
            const bool warned = r.err.find("warning: run " + (done ? complete : killed) +
                                           " is incomplete") != std::string::npos;
            CHECK(warned == !done);
        }
    }
}

TEST_CASE("CLI repose refuses a column width that would need billions of columns",
          "[integration]") {
    const auto run = known_copy("repose").string();
    // D = 0.2 m: 1e-12 m would be 2e11 columns (std::bad_alloc before the check).
    expect_refused("repose " + run + " --column-width 1e-12", "--column-width", "allowed: 1 to");
    expect_refused("repose " + run + " --column-width inf", "--column-width", "finite");
    CHECK(analyze("repose " + run + " --column-width 2.5e-6").rc == 0); // 80,000 columns
}

TEST_CASE("CLI refuses a run whose drum diameter is NaN", "[integration]") {
    const auto run = known_copy("nan-drum").string();
    test::set_meta(run, "drum_diameter", std::nan(""), H5T_NATIVE_DOUBLE);
    expect_refused("repose " + run, "/meta drum_diameter is nan", "allowed: a finite");
    expect_refused("rrte " + run, "/meta drum_diameter is nan", "allowed: a finite");
}

TEST_CASE("CLI caps si --repeats and spectrum --samples", "[integration]") {
    const auto run = known_copy("caps").string();
    expect_refused("si " + run + " --repeats 100000000", "--repeats", "allowed: 1..200");
    expect_refused("si " + run + " --repeats 201", "--repeats", "allowed: 1..200");
    CHECK(analyze("si " + run + " --repeats 200").rc == 0);
    expect_refused("spectrum " + run + " --estimator mc --samples 1000000000000", "--samples",
                   "allowed: 1..1000000");
}

TEST_CASE("CLI serve refuses limits that are not positive", "[integration]") {
    const auto data = dir() / "serve-data";
    fs::create_directories(data);
    for (const std::string opt : {"--max-grid-n -5", "--max-grid-n 0", "--max-windows 0",
                                  "--max-grid-cells -1", "--max-request-bytes 0"}) {
        // A free port: were the limit accepted, the service would serve (until the timeout).
        const auto r =
            analyze("serve --data-dir " + data.string() + " --bind 'tcp://127.0.0.1:*' " + opt,
                    "timeout 10 ");
        INFO(opt << "\nstderr: " << r.err);
        CHECK(r.rc == 2);
        CHECK(r.err.find(opt.substr(0, opt.find(' '))) != std::string::npos);
    }
}

TEST_CASE("CLI output that cannot be written whole leaves no file behind", "[integration]") {
    // A file-size limit of 4 KiB (SIGXFSZ ignored: writes fail with EFBIG) stands in for a
    // full disk: the outputs below are larger.
    const auto run = known_copy("full-disk").string();
    const auto out = dir() / "full";
    fs::create_directories(out);
    const std::string limit = "trap '' XFSZ; ulimit -f 4; ";
    struct Case {
        std::string args;
        std::vector<std::string> files;
    };
    const std::vector<Case> cases{
        {"rrte " + run + " --grid 40 --format h5 --out " + (out / "maps.h5").string(),
         {"maps.h5", "maps.xmf"}},
        {"rrte " + run + " --grid 40 --out " + (out / "maps.json").string(), {"maps.json"}},
        {"info " + run + " --format h5 --out " + (out / "info.h5").string(), {"info.h5"}},
    };
    for (const auto& c : cases) {
        const auto r = analyze(c.args, limit);
        INFO(c.args << "\nstderr: " << r.err);
        CHECK(r.rc == 2); // not a crash at exit (HDF5 closing a file whose write failed)
        const auto error = r.err.find("drumbeat-analyze: error: cannot");
        CHECK(error != std::string::npos);
        CHECK(r.err.find('\n', error) + 1 == r.err.size()); // one line, the last
        CHECK(fs::is_empty(out));                           // neither the output nor a temporary
        // Without the limit the same command writes the files.
        REQUIRE(analyze(c.args).rc == 0);
        for (const auto& f : c.files) {
            CHECK(fs::file_size(out / f) > 0);
        }
        CHECK(fs::file_size(out / c.files[0]) > 4096); // over the limit above
        fs::remove_all(out);
        fs::create_directories(out);
    }
}
