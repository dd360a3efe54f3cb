// drumbeat-record as a process: it is spawned (posix_spawn) listening on
// ipc in a temp dir; the test sends a run with a StreamSink or a raw ZeroMQ PUSH and checks the
// exit code, stderr and the file. The executable is built next to this suite
// (tests/scripts/recorder_stream.cmake makes the suite depend on it).
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "stream_test_support.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <csignal>
#include <fcntl.h>
#include <fstream>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

using namespace drumbeat;
using namespace std::chrono_literals;

namespace {

constexpr std::uint64_t kSeed = 31337;
constexpr std::uint32_t kParticles = 12;

std::filesystem::path record_exe() {
    return std::filesystem::path(DRUMBEAT_BINARY_DIR) / "bin" / "drumbeat-record";
}

class RecordProcess {
public:
    RecordProcess(const std::vector<std::string>& args, const std::filesystem::path& log)
        : m_log(log) {
        REQUIRE(std::filesystem::exists(record_exe()));
        std::vector<std::string> all = {record_exe().string()};
        all.insert(all.end(), args.begin(), args.end());
        std::vector<char*> argv;
        for (auto& a : all) {
            argv.push_back(a.data());
        }
        argv.push_back(nullptr);
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                         0644);
        const int rc = posix_spawn(&m_pid, argv[0], &actions, nullptr, argv.data(), environ);
        posix_spawn_file_actions_destroy(&actions);
        REQUIRE(rc == 0);
    }
    ~RecordProcess() {
        if (m_pid > 0) {
            ::kill(m_pid, SIGKILL);
            ::waitpid(m_pid, nullptr, 0);
        }
    }
    /// Waits (bounded) for "listening on" in its stderr.
    bool wait_listening(std::chrono::milliseconds limit = 10s) {
        const auto end = std::chrono::steady_clock::now() + limit;
        while (std::chrono::steady_clock::now() < end) {
            if (log().find("listening on") != std::string::npos) {
                return true;
            }
            std::this_thread::sleep_for(10ms);
        }
        return false;
    }
    /// Exit code, or -1 after `limit` (then it is killed).
    int wait_exit(std::chrono::milliseconds limit = 30s) {
        const auto end = std::chrono::steady_clock::now() + limit;
        while (std::chrono::steady_clock::now() < end) {
            int status = 0;
            if (::waitpid(m_pid, &status, WNOHANG) == m_pid) {
                m_pid = -1;
                return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
            }
            std::this_thread::sleep_for(10ms);
        }
        return -1;
    }
    void signal(int sig) { ::kill(m_pid, sig); }
    [[nodiscard]] std::string log() const {
        std::ifstream in(m_log);
        std::stringstream s;
        s << in.rdbuf();
        return s.str();
    }

private:
    pid_t m_pid = -1;
    std::filesystem::path m_log;
};

void play_run(recorder::EventSink& sink, const schema::RunMeta& meta, std::size_t batches) {
    sink.begin_run(meta);
    for (std::size_t b = 0; b < batches; ++b) {
        sink.write_events(test::synthetic_batch(kSeed, 1000 * b, 1000, true, kParticles));
        const double t = test::synthetic_event(kSeed, 1000 * b + 999).time;
        sink.write_frame(test::synthetic_frame(kSeed, b, t, kParticles));
        sink.write_ledger(test::synthetic_ledger(kSeed, b, t));
    }
    recorder::RunStatus status;
    status.end_time = 0.5;
    sink.end_run(status);
}

} // namespace

TEST_CASE("drumbeat-record records a streamed run into a complete file (exit 0)", "[integration]") {
    const auto dir = test::fresh_temp_dir("record-proc-ok");
    const std::string ep = test::ipc_endpoint(dir, "rec.sock");
    RecordProcess rec({"--listen", ep, "--out", (dir / "run.h5").string(), "--timeout", "5"},
                      dir / "stderr.txt");
    REQUIRE(rec.wait_listening());
    CHECK_THAT(rec.log(), Catch::Contains("drumbeat-record: listening on " + ep));
    const schema::RunMeta meta = test::stream_meta(kSeed, kParticles);
    recorder::StreamSink sink(ep, {.batch_events = 4096});
    play_run(sink, meta, 7);
    CHECK(sink.stats().receiver_closed);
    const int rc = rec.wait_exit();
    INFO(rec.log());
    CHECK(rc == 0);
    CHECK_FALSE(std::filesystem::exists(dir / "rec.sock")); // its socket file goes with it
    CHECK_THAT(rec.log(), Catch::Contains("complete") && Catch::Contains("7000 events"));
    const auto reader = schema::RunFileReader::open(dir / "run.h5");
    CHECK(reader.complete());
    CHECK(reader.meta().run_id == meta.run_id);
    REQUIRE(reader.event_count() == 7000);
    CHECK(reader.frame_count() == 7);
    schema::EventBatch got;
    reader.read_events(0, 7000, schema::event_columns::all, got);
    std::uint64_t bad = 0;
    for (std::uint64_t i = 0; i < 7000; ++i) {
        bad += test::same_bits(got.events[i], test::synthetic_event(kSeed, i)) ? 0 : 1;
        bad += test::same_bits(got.ids[i], test::synthetic_ids(i, kParticles)) ? 0 : 1;
    }
    CHECK(bad == 0);
    std::filesystem::remove_all(dir);
}

TEST_CASE("drumbeat-record rejects garbage and wrong versions and keeps recording",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("record-proc-garbage");
    const std::string ep = test::ipc_endpoint(dir, "rec.sock");
    RecordProcess rec({"--listen", ep, "--out", (dir / "run.h5").string()}, dir / "stderr.txt");
    REQUIRE(rec.wait_listening());
    const schema::RunMeta meta = test::stream_meta(kSeed, kParticles);
    schema::WireEncoder enc(schema::RunId::from_hex(meta.run_id));
    test::RawSender tx(ep);
    tx.send_text({"garbage"});
    tx.send(enc.hello(meta));
    auto events = enc.events(test::synthetic_batch(kSeed, 0, 100, false, kParticles));
    auto wrong = events;
    wrong[1][4] = std::byte{9}; // schema version 9
    tx.send(wrong);
    auto truncated = events;
    truncated[1].resize(40);
    tx.send(truncated);
    tx.send(events);
    schema::StreamTotals totals;
    totals.complete = true;
    totals.events = 100;
    totals.end_time = 1;
    tx.send(enc.bye(totals));
    const int rc = rec.wait_exit();
    const std::string log = rec.log();
    INFO(log);
    CHECK(rc == 0);
    CHECK_THAT(log, Catch::Contains("rejected 3"));
    CHECK_THAT(log, Catch::Contains("version 9"));
    const auto reader = schema::RunFileReader::open(dir / "run.h5");
    CHECK(reader.complete());
    CHECK(reader.event_count() == 100);
    std::filesystem::remove_all(dir);
}

TEST_CASE("drumbeat-record: a sender killed mid-run leaves a valid incomplete file (exit 1)",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("record-proc-died");
    const std::string ep = test::ipc_endpoint(dir, "rec.sock");
    RecordProcess rec({"--listen", ep, "--out", (dir / "run.h5").string(), "--timeout", "0.5"},
                      dir / "stderr.txt");
    REQUIRE(rec.wait_listening());
    const schema::RunMeta meta = test::stream_meta(kSeed, kParticles);
    {
        // Destroyed without end_run: the wire sees what a killed simulator leaves, no bye.
        recorder::StreamSink sink(ep, {.batch_events = 500});
        sink.begin_run(meta);
        sink.write_events(test::synthetic_batch(kSeed, 0, 3000, true, kParticles));
    }
    const int rc = rec.wait_exit();
    const std::string log = rec.log();
    INFO(log);
    CHECK(rc == 1);
    CHECK_THAT(log, Catch::Contains("no message for 0.5 s") && Catch::Contains("INCOMPLETE"));
    const auto reader = schema::RunFileReader::open(dir / "run.h5");
    CHECK_FALSE(reader.complete());
    CHECK(reader.event_count() == 3000);
    std::filesystem::remove_all(dir);
}

TEST_CASE("drumbeat-record: SIGTERM closes the file incomplete (exit 1), bad options exit 2",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("record-proc-term");
    const std::string ep = test::ipc_endpoint(dir, "rec.sock");
    RecordProcess rec({"--listen", ep, "--out", (dir / "run.h5").string(), "--timeout", "60"},
                      dir / "stderr.txt");
    REQUIRE(rec.wait_listening());
    const schema::RunMeta meta = test::stream_meta(kSeed, kParticles);
    schema::WireEncoder enc(schema::RunId::from_hex(meta.run_id));
    test::RawSender tx(ep);
    tx.send(enc.hello(meta));
    tx.send(enc.events(test::synthetic_batch(kSeed, 0, 1234, false, kParticles)));
    std::this_thread::sleep_for(300ms);
    rec.signal(SIGTERM);
    const int rc = rec.wait_exit();
    INFO(rec.log());
    CHECK(rc == 1);
    CHECK_THAT(rec.log(), Catch::Contains("stopped by a signal"));
    CHECK_FALSE(std::filesystem::exists(dir / "rec.sock"));
    const auto reader = schema::RunFileReader::open(dir / "run.h5");
    CHECK_FALSE(reader.complete());
    CHECK(reader.event_count() == 1234);

    RecordProcess bad_out({"--listen", test::ipc_endpoint(dir, "b.sock"), "--out",
                           (dir / "no-such-dir" / "x.h5").string()},
                          dir / "stderr2.txt");
    CHECK(bad_out.wait_exit() == 2);
    CHECK_THAT(bad_out.log(), Catch::StartsWith("drumbeat-record: error: "));
    RecordProcess bad_ep({"--listen", "udp://x", "--out", (dir / "y.h5").string()},
                         dir / "stderr3.txt");
    CHECK(bad_ep.wait_exit() == 2);
    RecordProcess bad_timeout({"--listen", test::ipc_endpoint(dir, "c.sock"), "--out",
                               (dir / "z.h5").string(), "--timeout", "0"},
                              dir / "stderr4.txt");
    CHECK(bad_timeout.wait_exit() == 2);
    std::filesystem::remove_all(dir);
}

TEST_CASE("drumbeat-record refuses at start an empty --out and one another process holds",
          "[integration]") {
    // Both used to be found only at the hello, when the sender is stopped and its run lost.
    const auto dir = test::fresh_temp_dir("record-proc-out");
    RecordProcess empty(
        {"--listen", test::ipc_endpoint(dir, "a.sock"), "--out", "", "--wait", "30"},
        dir / "stderr1.txt");
    CHECK(empty.wait_exit() == 2);
    CHECK_THAT(empty.log(), Catch::StartsWith("drumbeat-record: error: --out: empty"));
    const auto held = dir / "held.h5";
    {
        auto writer = schema::RunFileWriter::create(held, test::stream_meta(kSeed, kParticles));
        RecordProcess busy(
            {"--listen", test::ipc_endpoint(dir, "b.sock"), "--out", held.string(), "--wait", "30"},
            dir / "stderr2.txt");
        CHECK(busy.wait_exit() == 2);
        CHECK_THAT(busy.log(), Catch::StartsWith("drumbeat-record: error: the run file " +
                                                 held.string() + " is open in another process"));
        writer.close();
    }
    CHECK(schema::RunFileReader::open(held).complete()); // the other's file, untouched
    std::filesystem::remove_all(dir);
}

TEST_CASE("drumbeat-record --forward pub: passes the run on to a live viewer", "[integration]") {
    const auto dir = test::fresh_temp_dir("record-proc-forward");
    const std::string ep = test::ipc_endpoint(dir, "rec.sock");
    const std::string live = test::ipc_endpoint(dir, "live.sock");
    // The viewer connects first (the ipc path is known); the forwarder binds when it starts and
    // waits its join_wait before the hello.
    recorder::StreamReceiver viewer(
        {.endpoint = live, .mode = recorder::ReceiveMode::sub_connect, .high_water_mark = 10000});
    RecordProcess rec(
        {"--listen", ep, "--out", (dir / "run.h5").string(), "--forward", "pub:" + live},
        dir / "stderr.txt");
    REQUIRE(rec.wait_listening());
    CHECK_THAT(rec.log(), Catch::Contains("forwarding on pub:" + live));
    // The forwarder sends nothing before the viewer's SUB is attached: wait for that (ZeroMQ
    // reconnects every 100 ms), bounded.
    REQUIRE(viewer.wait_connected(10s));
    const schema::RunMeta meta = test::stream_meta(kSeed, kParticles);
    recorder::StreamSink sink(ep, {});
    play_run(sink, meta, 3);
    std::uint64_t events = 0;
    bool hello = false;
    bool bye = false;
    for (int guard = 0; guard < 1000 && !bye; ++guard) {
        auto m = viewer.receive(5s);
        if (!m) {
            break;
        }
        hello = hello || m->type() == schema::WireType::hello;
        bye = m->type() == schema::WireType::bye;
        if (auto* e = std::get_if<schema::EventsMessage>(&m->body)) {
            events += e->batch.size();
        }
    }
    CHECK(rec.wait_exit() == 0);
    CHECK_FALSE(std::filesystem::exists(dir / "rec.sock"));
    CHECK_FALSE(std::filesystem::exists(dir / "live.sock")); // the --forward PUB's
    CHECK(hello);
    CHECK(bye);
    CHECK(events == 3000); // nothing dropped: the viewer keeps up with 3 small messages
    CHECK(viewer.stats().missed == 0);
    std::filesystem::remove_all(dir);
}

TEST_CASE("drumbeat-record binds other interfaces only with --allow-remote", "[integration]") {
    const auto dir = test::fresh_temp_dir("record-proc-remote");
    // Before the rule, this bound every interface and waited for a hello.
    RecordProcess open(
        {"--listen", "tcp://0.0.0.0:*", "--out", (dir / "a.h5").string(), "--wait", "0.2"},
        dir / "stderr1.txt");
    CHECK(open.wait_exit() == 2);
    CHECK_THAT(open.log(), Catch::StartsWith("drumbeat-record: error: --listen: 'tcp://0.0.0.0:*' "
                                             "is reachable from other machines") &&
                               Catch::Contains("--allow-remote"));
    RecordProcess forward({"--listen", test::ipc_endpoint(dir, "f.sock"), "--out",
                           (dir / "b.h5").string(), "--forward", "pub:tcp://*:*", "--wait", "0.2"},
                          dir / "stderr2.txt");
    CHECK(forward.wait_exit() == 2);
    CHECK_THAT(forward.log(), Catch::Contains("--forward: 'tcp://*:*' is reachable"));
    RecordProcess allowed({"--listen", "tcp://0.0.0.0:*", "--out", (dir / "c.h5").string(),
                           "--wait", "0.2", "--allow-remote"},
                          dir / "stderr3.txt");
    CHECK(allowed.wait_exit() == 1); // bound; no hello within 0.2 s
    CHECK_THAT(allowed.log(), Catch::Contains("listening on tcp://0.0.0.0:"));
    RecordProcess localhost(
        {"--listen", "tcp://localhost:*", "--out", (dir / "d.h5").string(), "--wait", "0.2"},
        dir / "stderr4.txt");
    CHECK(localhost.wait_exit() == 1);
    CHECK_THAT(localhost.log(), Catch::Contains("listening on tcp://127.0.0.1:"));
    std::filesystem::remove_all(dir);
}

TEST_CASE("drumbeat-record: an ipc path it did not create is refused and kept (exit 2)",
          "[integration]") {
    // libzmq unlinked whatever was at --listen's path and left its own socket file there.
    const auto dir = test::fresh_temp_dir("record-proc-ipc-path");
    const auto notes = dir / "notes.txt";
    std::ofstream(notes) << "keep me\n";
    RecordProcess file({"--listen", test::ipc_endpoint(dir, "notes.txt"), "--out",
                        (dir / "a.h5").string(), "--wait", "0.2"},
                       dir / "stderr1.txt");
    CHECK(file.wait_exit() == 2);
    CHECK_THAT(file.log(), Catch::StartsWith("drumbeat-record: error: stream receiver: cannot bind "
                                             "'ipc://" +
                                             notes.string() + "': " + notes.string() +
                                             " exists and is a regular file, not a socket"));
    std::ifstream in(notes);
    std::string line;
    std::getline(in, line);
    CHECK(line == "keep me");
    CHECK_FALSE(std::filesystem::exists(dir / "a.h5"));
    // --forward on a folder: refused before anything is bound; --listen's file goes again.
    std::filesystem::create_directory(dir / "folder");
    RecordProcess forward({"--listen", test::ipc_endpoint(dir, "rec.sock"), "--out",
                           (dir / "b.h5").string(), "--forward",
                           "pub:" + test::ipc_endpoint(dir, "folder"), "--wait", "0.2"},
                          dir / "stderr2.txt");
    CHECK(forward.wait_exit() == 2);
    CHECK_THAT(forward.log(), Catch::Contains("is a folder, not a socket"));
    CHECK(std::filesystem::is_directory(dir / "folder"));
    CHECK_FALSE(std::filesystem::exists(dir / "rec.sock"));
    // --forward to --listen's own path: libzmq took the receiver's file over (the sender then
    // reached the forwarder); refused now, and the receiver's file goes on the way out.
    RecordProcess same({"--listen", test::ipc_endpoint(dir, "same.sock"), "--out",
                        (dir / "s.h5").string(), "--forward",
                        "pub:" + test::ipc_endpoint(dir, "same.sock"), "--wait", "0.2"},
                       dir / "stderr4.txt");
    CHECK(same.wait_exit() == 2);
    CHECK_THAT(same.log(), Catch::Contains("a process is already listening on " +
                                           (dir / "same.sock").string() + " (address in use)"));
    CHECK_FALSE(std::filesystem::exists(dir / "same.sock"));
    // No hello within --wait (exit 1): the socket file goes too.
    RecordProcess idle({"--listen", test::ipc_endpoint(dir, "idle.sock"), "--out",
                        (dir / "c.h5").string(), "--wait", "0.2"},
                       dir / "stderr3.txt");
    CHECK(idle.wait_exit() == 1);
    CHECK_THAT(idle.log(), Catch::Contains("no hello within 0.2 s"));
    CHECK_FALSE(std::filesystem::exists(dir / "idle.sock"));
    std::filesystem::remove_all(dir);
}
