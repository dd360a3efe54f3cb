// drumbeat-analyze live end to end: the binary listens (PULL, ipc), the test pushes a synthetic
// stream. A whole stream exits 0 with "complete": true; a stream without bye, or with a message
// the recorder would refuse (pair index 200), still writes its result, with "complete": false,
// and exits 1 with one line saying why.
#include "drumbeat/schema/wire_encoder.hpp"
#include "service_test_run.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <zmq.hpp>

using namespace drumbeat;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

/// hello, 10 events messages of 100 events (t = 0.001·k s), one frame, then a bye unless
/// `bye` is false; the events message `bad` (if < 10) carries a pair index of 200.
std::vector<schema::WireMessage> stream(bool bye, std::size_t bad) {
    const schema::RunMeta meta = test::service_meta();
    schema::WireEncoder enc(schema::RunId::from_hex(meta.run_id));
    std::vector<schema::WireMessage> wire{enc.hello(meta)};
    schema::Frame f;
    f.time = 0.0;
    f.position.assign(12, 0.1f);
    f.velocity.assign(12, 0.0f);
    wire.push_back(enc.frame(f));
    for (std::size_t k = 0; k < 10; ++k) {
        schema::EventBatch b;
        for (int r = 0; r < 100; ++r) {
            schema::CollisionEvent e{};
            e.time = 0.001 * (static_cast<double>(k) * 100 + r);
            e.position[0] = 0.1f;
            e.position[1] = 0.1f;
            e.position[2] = 0.5f;
            e.energy_normal = 1e-3f;
            e.pair = static_cast<std::uint8_t>(k == bad && r == 7 ? 200 : 1);
            b.events.push_back(e);
        }
        wire.push_back(enc.events(b));
    }
    if (bye) {
        wire.push_back(enc.bye(schema::StreamTotals{true, "complete", 1.0, 1000, 1, 0}));
    }
    return wire;
}

struct LiveResult {
    int rc = -1;
    nlohmann::json out;
    std::string err;
    bool socket_left = true; ///< the --listen socket file is still there after the exit
};

LiveResult run_live(const std::string& name, const std::vector<schema::WireMessage>& wire) {
    const auto dir = test::fresh_temp_dir("cli-live-" + name);
    const auto bin = fs::path(DRUMBEAT_BINARY_DIR) / "bin" / "drumbeat-analyze";
    const std::string endpoint = "ipc://" + (dir / "live.ipc").string();
    const auto err = dir / "stderr.txt";
    const auto rc = dir / "rc.txt";
    const std::string cmd = "( " + bin.string() + " live --listen " + endpoint +
                            " --every 0 --idle-timeout 1 --grid 2 --out " +
                            (dir / "live.json").string() + " 2> " + err.string() + "; echo $? > " +
                            rc.string() + " ) &";
    REQUIRE(std::system(cmd.c_str()) == 0);
    const auto wait_for = [](const std::function<bool()>& done) {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
        while (!done() && std::chrono::steady_clock::now() < deadline) {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        return done();
    };
    REQUIRE(wait_for([&] { return slurp(err).find("listening on") != std::string::npos; }));
    {
        zmq::context_t ctx;
        zmq::socket_t push(ctx, zmq::socket_type::push);
        push.set(zmq::sockopt::linger, 5000);
        push.connect(endpoint);
        for (const auto& m : wire) {
            for (std::size_t p = 0; p < m.size(); ++p) {
                push.send(zmq::buffer(m[p].data(), m[p].size()),
                          p + 1 < m.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
            }
        }
    }
    REQUIRE(wait_for([&] { return !slurp(rc).empty(); }));
    LiveResult r;
    r.rc = std::stoi(slurp(rc));
    r.err = slurp(err);
    r.socket_left = fs::exists(fs::symlink_status(dir / "live.ipc"));
    const std::string out = slurp(dir / "live.json");
    r.out = nlohmann::json::parse(out.empty() ? "null" : out);
    return r;
}

} // namespace

TEST_CASE("CLI live: a whole stream exits 0 and says complete", "[integration]") {
    const auto r = run_live("whole", stream(true, 99));
    INFO(r.err);
    CHECK(r.rc == 0);
    CHECK(r.out["complete"] == true);
    CHECK(r.out["events"] == 1000);
    CHECK_FALSE(r.socket_left);
}

TEST_CASE("CLI live: a stream without bye is incomplete and exits 1", "[integration]") {
    const auto r = run_live("no-bye", stream(false, 99));
    INFO(r.err);
    CHECK(r.rc == 1);
    CHECK(r.out["complete"] == false);
    CHECK(r.err.find("drumbeat-analyze: error: live: the stream from") != std::string::npos);
    CHECK(r.err.find("(no bye)") != std::string::npos);
    CHECK_FALSE(r.socket_left);
}

TEST_CASE("CLI live: a stream with pair index 200 is incomplete and exits 1", "[integration]") {
    const auto r = run_live("pair-200", stream(true, 4));
    INFO(r.err);
    CHECK(r.rc == 1);
    CHECK(r.out["complete"] == false);
    CHECK(r.out["events"] == 900); // the bad message is dropped whole
    CHECK(r.err.find("pair index 200") != std::string::npos);
    CHECK(r.err.find("1 messages refused") != std::string::npos);
}

TEST_CASE("CLI live --listen ipc: leaves no socket file and keeps a file it did not make",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("cli-live-ipc-file");
    const auto bin = fs::path(DRUMBEAT_BINARY_DIR) / "bin" / "drumbeat-analyze";
    // `then`: what the shell does next (empty: wait for the end).
    const auto run = [&](const fs::path& socket, const std::string& options,
                         const std::string& then = "") {
        const std::string cmd = bin.string() + " live --listen ipc://" + socket.string() +
                                " --every 0 --grid 2 --out " + (dir / "live.json").string() + " " +
                                options + " 2> " + (dir / "stderr.txt").string() + then;
        const int status = std::system(cmd.c_str());
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    };
    // Nothing arrives within --idle-timeout: "no hello received" (exit 2), the file is gone.
    CHECK(run(dir / "idle.ipc", "--idle-timeout 0.3") == 2);
    CHECK_THAT(slurp(dir / "stderr.txt"), Catch::Contains("no hello received"));
    CHECK_FALSE(fs::exists(fs::symlink_status(dir / "idle.ipc")));
    // Ctrl-C (SIGINT, handled): the same.
    const auto socket = dir / "int.ipc";
    CHECK(run(socket, "",
              " & pid=$!; for i in $(seq 100); do [ -S " + socket.string() +
                  " ] && break; sleep 0.1; done; kill -INT $pid; wait $pid") == 2);
    CHECK_THAT(slurp(dir / "stderr.txt"), Catch::Contains("no hello received"));
    CHECK_FALSE(fs::exists(fs::symlink_status(socket)));
    // A regular file at the path: refused (exit 2), and kept as it was.
    std::ofstream(dir / "notes.txt") << "keep me";
    CHECK(run(dir / "notes.txt", "--idle-timeout 0.3") == 2);
    CHECK_THAT(slurp(dir / "stderr.txt"),
               Catch::Contains("exists and is a regular file, not a socket; it is never replaced"));
    CHECK(slurp(dir / "notes.txt") == "keep me");
}
