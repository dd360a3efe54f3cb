// drumbeat-analyze refusing what it cannot answer truly, in one line with exit code 2: a run
// file another process is writing (HDF5's file lock; every command that opens run files), and
// option values that used to be taken silently as something else (an empty --pairs as the
// default pair, --seed -1 as 2^64 - 1) or refused naming another option.
#include "cli_process.hpp"
#include "file_test_runs.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <cstdlib>
#include <fcntl.h>
#include <fstream>
#include <sstream>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace drumbeat;
namespace fs = std::filesystem;

namespace {

using Result = test::CliResult;
using test::slurp;

const fs::path& dir() {
    static const auto d = test::shared_temp_dir("cli-refusal");
    return d;
}

const fs::path& known() {
    static const auto p = [] {
        const auto path = dir() / "known.h5";
        test::write_known_run(path);
        return path;
    }();
    return p;
}

/// Runs drumbeat-analyze with `args`; `env` goes before it in the shell.
Result analyze(const std::string& args, const std::string& env = "") {
    return test::run_analyze(dir(), args, env);
}

/// `env` as for analyze() (a `timeout 10` there makes a command that would wait fail instead).
void expect_refused(const std::string& args, const std::vector<std::string>& words,
                    const std::string& env = "") {
    const auto r = analyze(args, env);
    INFO(args << "\nstderr: " << r.err);
    CHECK(r.rc == 2);
    CHECK(r.err.rfind("drumbeat-analyze: error: ", 0) == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    for (const auto& w : words) {
        CHECK(r.err.find(w) != std::string::npos);
    }
    CHECK(r.out.empty());
}

} // namespace

TEST_CASE("CLI refuses a run file another process is writing, saying what to do", "[integration]") {
    // The lock a live drumbeat-sim holds on its run file (HDF5's flock LOCK_EX), held here by
    // the test process for every drumbeat-analyze it starts.
    const auto run = dir() / "live.h5";
    fs::copy_file(known(), run, fs::copy_options::overwrite_existing);
    const int fd = ::open(run.c_str(), O_RDONLY | O_CLOEXEC);
    REQUIRE(fd >= 0);
    REQUIRE(::flock(fd, LOCK_EX | LOCK_NB) == 0);
    const std::string r = run.string();
    const std::vector<std::string> words{r, "is open for writing in another process",
                                         "a run in progress", "HDF5_USE_FILE_LOCKING=FALSE"};
    for (const std::string& args :
         {"info " + r, "rrte " + r, "si " + r, "lacey " + r, "spectrum " + r,
          "timeseries " + r + " --width 0.3 --step 0.25", "repose " + r,
          "compare " + known().string() + " " + r,
          "repack " + r + " " + (dir() / "copy.h5").string() + " --compression lz4"}) {
        expect_refused(args, words);
    }
    // With HDF5's locking off, as the message offers, the file reads.
    const auto unlocked = analyze("info " + r, "HDF5_USE_FILE_LOCKING=FALSE");
    CHECK(unlocked.rc == 0);
    CHECK(unlocked.out.find("\"events\"") != std::string::npos);
    ::close(fd);
    CHECK(analyze("info " + r).rc == 0);
}

TEST_CASE("CLI refuses an empty --pairs and a negative --seed, naming the option",
          "[integration]") {
    const std::string k = known().string();
    expect_refused("rrte " + k + " --pairs ''", {"--pairs", "empty", "'all'"});
    expect_refused("spectrum " + k + " --pairs ''", {"--pairs", "empty"});
    expect_refused("si " + k + " --seed -1",
                   {"--seed", "'-1'", "allowed: 0..18446744073709551615"});
    expect_refused("si " + k + " --seed 18446744073709551616", {"--seed", "allowed: 0.."});
    expect_refused("spectrum " + k + " --estimator mc --seed -1", {"--seed", "'-1'"});
    expect_refused("spectrum " + k + " --estimator mc --samples -1",
                   {"--samples", "'-1'", "allowed: 1..1000000"});
    CHECK(analyze("si " + k + " --seed 18446744073709551615").rc == 0);
    // Each refusal names the option at fault, and a huge window count stays short.
    expect_refused("spectrum " + k + " --emin 0", {"--emin"});
    expect_refused("spectrum " + k + " --emax inf", {"--emax"});
    expect_refused("timeseries " + k + " --width 0.3 --step -1", {"--step"});
    expect_refused("timeseries " + k + " --width 0.3 --step 1e-300",
                   {"--step", "sliding windows", "allowed: at most", "a step of at least"});
    CHECK(analyze("timeseries " + k + " --width 0.3 --step 1e-300").err.size() < 300);
    // A NaN idle timeout waited forever (NaN compares false), a negative one too (never
    // exceeded, as 0): refused before listening, naming the range and what 0 means.
    expect_refused("live --listen ipc://" + (dir() / "live.sock").string() + " --idle-timeout nan",
                   {"--idle-timeout", "nan s; allowed: a finite number of seconds >= 0"},
                   "timeout 10");
    for (const char* v : {"-1", "-1e-300"}) {
        expect_refused("live --listen ipc://" + (dir() / "live.sock").string() +
                           " --idle-timeout " + v,
                       {"--idle-timeout", "allowed: a finite number of seconds >= 0",
                        "0: wait until the bye or Ctrl-C"},
                       "timeout 10");
    }
    // CLI11's positive-number check printed 1.8e308 in 300 digits.
    for (const char* v : {"-1", "0", "nan", "x"}) {
        expect_refused("serve --data-dir " + dir().string() + " --cache-mib " + v,
                       {"--cache-mib", "allowed: a positive number of MiB"});
        CHECK(analyze("serve --data-dir " + dir().string() + " --cache-mib " + v).err.size() < 200);
    }
}

TEST_CASE("CLI import shows a control character in a bad cell escaped", "[integration]") {
    // A NUL in a cell used to end the message there ("bad value 'closed").
    const auto csv = dir() / "nul.csv";
    {
        std::ofstream f(csv, std::ios::binary);
        f << "time,x,y,z,pair,energy,kind\n0.1,0,0,0.01,abrasive-media,1e-9,closed";
        f.put('\0');
        f << "x\n";
    }
    expect_refused("import " + csv.string() +
                       " --drum 0.1:0.04:60 --species abrasive:abrasive:0.006:2500 --species "
                       "media:media:0.012:2500 --out " +
                       (dir() / "nul.h5").string(),
                   {"nul.csv:2", "column 'kind': bad value 'closed\\u0000x'; allowed:"});
    CHECK_FALSE(fs::exists(dir() / "nul.h5"));
}

TEST_CASE("CLI --out on a named pipe writes into the pipe and leaves it a pipe", "[integration]") {
    // The output used to go to a temporary renamed onto the destination: the FIFO was replaced
    // by a plain file and its reader never saw a byte (for root, --out /dev/null or /dev/stdout
    // replaced the device node the same way; not tried here for that reason).
    const auto fifo = dir() / "pipe";
    fs::remove(fifo);
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    const auto got = dir() / "from-pipe.json";
    const auto r =
        analyze("info " + known().string() + " --out " + fifo.string(),
                "timeout 10 cat " + fifo.string() + " > " + got.string() + " 2>/dev/null & ");
    // the shell's "cat &" runs beside drumbeat-analyze; wait for it to see the end of the pipe
    for (int k = 0; k < 100 && slurp(got).find('\n') == std::string::npos; ++k) {
        ::usleep(50000);
    }
    CHECK(r.rc == 0);
    CHECK(fs::is_fifo(fifo));
    CHECK(slurp(got).rfind("{\"complete\":true", 0) == 0);
    CHECK(slurp(got).find("\"events\"") != std::string::npos);
    fs::remove(fifo);
}

TEST_CASE("CLI refuses an --out that is a folder or in a missing folder before the analysis",
          "[integration]") {
    // (it failed only when the result was renamed onto the folder, after the whole analysis)
    const std::string k = known().string();
    const std::string d = dir().string();
    expect_refused("rrte " + k + " --out " + d, {"--out", d + " is a folder", "a file path"});
    expect_refused("info " + k + " --out " + d, {"--out", "is a folder"});
    expect_refused("si " + k + " --out " + d + "/missing/si.json",
                   {"--out", d + "/missing does not exist", "an existing folder"});
    const auto fine = analyze("info " + k + " --out " + d + "/info.json");
    CHECK(fine.rc == 0);
    CHECK(fs::exists(dir() / "info.json"));
}

TEST_CASE("CLI live refuses a bad --listen or --connect address naming the option",
          "[integration]") {
    // They were refused as "stream receiver endpoint", with the forms of a sender's --stream
    // spec (PUSH that connects, pub:...) as the allowed ones.
    expect_refused("live --connect udp://127.0.0.1:5555 --idle-timeout 1",
                   {"--connect 'udp://127.0.0.1:5555': unknown transport; allowed: "
                    "tcp://HOST:PORT or ipc:///PATH"});
    expect_refused("live --connect tcp://127.0.0.1:* --idle-timeout 1",
                   {"--connect 'tcp://127.0.0.1:*': port '*' is only allowed where the socket "
                    "binds"});
    expect_refused("live --listen tcp://127.0.0.1:70000 --idle-timeout 1",
                   {"--listen 'tcp://127.0.0.1:70000': port '70000' is not in 1..65535; "
                    "allowed: tcp://HOST:PORT, tcp://HOST:* (the system picks the port) or "
                    "ipc:///PATH"});
    const std::string too_long = "ipc:///" + std::string(110, 'x');
    expect_refused("live --listen " + too_long + " --idle-timeout 1",
                   {"--listen '" + too_long + "': the socket path has 111 bytes"});
    expect_refused("serve --data-dir " + dir().string() + " --bind " + too_long,
                   {"--bind '" + too_long + "': the socket path has 111 bytes"});
}
