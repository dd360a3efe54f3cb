// QueryServer over real ZeroMQ sockets on loopback: fuzzed bytes, multipart and oversized
// requests, many concurrent clients, shutdown; the loopback-only bind policy.
#include "drumbeat/analyzer/query_server.hpp"
#include "drumbeat/schema/error.hpp"
#include "service_test_run.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <random>
#include <thread>
#include <zmq.hpp>

using namespace drumbeat;
using namespace drumbeat::analyzer;
using nlohmann::json;

namespace {

/// A service + server on tcp://127.0.0.1:* served by a thread for the test's lifetime.
struct Running {
    std::filesystem::path data = test::fresh_temp_dir("service-socket");
    std::unique_ptr<QueryService> service;
    std::unique_ptr<QueryServer> server;
    std::thread thread;
    std::uint64_t answered = 0;

    explicit Running(bool allow_shutdown) {
        test::write_service_run(data / "run.h5");
        QueryServiceOptions o;
        o.data_dir = data;
        o.allow_shutdown = allow_shutdown;
        service = std::make_unique<QueryService>(o);
        QueryServerOptions so;
        so.bind = "tcp://127.0.0.1:*";
        so.poll = std::chrono::milliseconds(20);
        server = std::make_unique<QueryServer>(*service, so);
        thread = std::thread([this] { answered = server->serve(); });
    }
    ~Running() {
        server->stop();
        thread.join();
    }
};

/// One request/reply over a REQ socket, with a receive timeout so a test cannot hang.
json ask(zmq::socket_t& req, std::string_view bytes) {
    req.send(zmq::buffer(bytes.data(), bytes.size()), zmq::send_flags::none);
    zmq::message_t reply;
    REQUIRE(req.recv(reply, zmq::recv_flags::none));
    return json::parse(reply.to_string());
}

zmq::socket_t client(zmq::context_t& ctx, const std::string& endpoint) {
    zmq::socket_t s(ctx, zmq::socket_type::req);
    s.set(zmq::sockopt::rcvtimeo, 10000);
    s.set(zmq::sockopt::linger, 0);
    s.connect(endpoint);
    return s;
}

} // namespace

TEST_CASE("Loopback-only bind policy", "[unit]") {
    CHECK(is_loopback_endpoint("tcp://127.0.0.1:5557"));
    CHECK(is_loopback_endpoint("tcp://127.1.2.3:*"));
    CHECK(is_loopback_endpoint("tcp://localhost:5557"));
    CHECK(is_loopback_endpoint("tcp://[::1]:5557"));
    CHECK(is_loopback_endpoint("ipc:///tmp/x.sock"));
    CHECK_FALSE(is_loopback_endpoint("tcp://*:5557"));
    CHECK_FALSE(is_loopback_endpoint("tcp://0.0.0.0:5557"));
    CHECK_FALSE(is_loopback_endpoint("tcp://192.168.1.10:5557"));
    CHECK_FALSE(is_loopback_endpoint("tcp://eth0:5557"));
    CHECK_FALSE(is_loopback_endpoint("tcp://127.0.0.1.example.com:5557"));
    CHECK_FALSE(is_loopback_endpoint("tcp://[::]:5557"));
    CHECK_FALSE(is_loopback_endpoint("udp://127.0.0.1:5557"));

    const auto data = test::fresh_temp_dir("service-bind");
    QueryServiceOptions o;
    o.data_dir = data;
    QueryService service(o);
    CHECK_THROWS_AS(QueryServer(service, {"tcp://*:0", false}), ConfigError);
    CHECK_THROWS_AS(QueryServer(service, {"tcp://0.0.0.0:*", false}), ConfigError);
    CHECK_THROWS_AS(QueryServer(service, {"bogus", false}), ConfigError);
    QueryServer remote(service, {"tcp://0.0.0.0:*", true}); // allowed when asked for
    CHECK(remote.endpoint().rfind("tcp://0.0.0.0:", 0) == 0);
}

TEST_CASE("Service over ZeroMQ answers fuzzed and malformed requests and keeps serving",
          "[integration]") {
    Running run(false);
    zmq::context_t ctx;
    auto req = client(ctx, run.server->endpoint());
    std::mt19937_64 rng(42);
    const std::string seeds[] = {R"({"op":"rrte","run":"run.h5","grid":[2],"window":[[0,4]]})",
                                 R"({"op":"info","run":"../run.h5"})", R"({"op":"ping"})"};
    for (int k = 0; k < 200; ++k) {
        std::string bytes = seeds[k % 3];
        // Mutate: flip, insert or truncate a few bytes.
        const int edits = 1 + static_cast<int>(rng() % 4);
        for (int e = 0; e < edits && !bytes.empty(); ++e) {
            const std::size_t at = rng() % bytes.size();
            switch (rng() % 3) {
            case 0:
                bytes[at] = static_cast<char>(rng() % 256);
                break;
            case 1:
                bytes.insert(at, 1, "{}[]\",:0a\\"[rng() % 10]);
                break;
            default:
                bytes.resize(at);
            }
        }
        const json reply = ask(req, bytes);
        REQUIRE(reply.contains("ok"));
        if (reply["ok"] == false) {
            CHECK(reply["error"]["code"].is_string());
        }
    }
    // Random binary.
    for (int k = 0; k < 50; ++k) {
        std::string bytes(rng() % 300, '\0');
        for (auto& c : bytes) {
            c = static_cast<char>(rng() % 256);
        }
        CHECK(ask(req, bytes)["ok"] == false);
    }
    // Oversized (over the 64 KiB request limit, under ZeroMQ's 16 MiB message cap).
    const json big = ask(req, std::string(200 * 1024, 'x'));
    CHECK(big["error"]["code"] == "too_large");
    // Multipart.
    req.send(zmq::str_buffer("{\"op\":"), zmq::send_flags::sndmore);
    req.send(zmq::str_buffer("\"ping\"}"), zmq::send_flags::none);
    zmq::message_t reply;
    REQUIRE(req.recv(reply, zmq::recv_flags::none));
    CHECK(json::parse(reply.to_string())["error"]["code"] == "bad_request");
    // Shutdown is refused without the flag; the service still answers.
    CHECK(ask(req, R"({"op":"shutdown"})")["error"]["code"] == "forbidden");
    const json ok = ask(req, R"({"op":"rrte","run":"run.h5","grid":[2],"normalize":"none"})");
    REQUIRE(ok["ok"] == true);
    CHECK(ok["result"]["results"][0]["energy"].get<double>() == Approx(7.0));
}

TEST_CASE("Service serves 8 concurrent clients and shuts down on request", "[integration]") {
    Running run(true);
    std::atomic<int> correct{0};
    std::atomic<int> wrong{0};
    {
        zmq::context_t ctx;
        std::vector<std::thread> clients;
        for (int c = 0; c < 8; ++c) {
            clients.emplace_back([&, c] {
                auto req = client(ctx, run.server->endpoint());
                for (int k = 0; k < 20; ++k) {
                    // Window [0, 4) (7 J) or [1, 3) (6 J) on grid 1 or 2; every few a bad one.
                    const bool narrow = (c + k) % 2 == 1;
                    const json q = {
                        {"op", "rrte"},        {"run", (k % 5 == 4) ? "../run.h5" : "run.h5"},
                        {"grid", 1 + (k % 2)}, {"window", narrow ? json{1, 3} : json{0, 4}},
                        {"normalize", "none"}, {"id", c * 100 + k}};
                    json r;
                    try {
                        r = ask(req, q.dump());
                    } catch (...) {
                        ++wrong;
                        return;
                    }
                    const bool ok_id = r["id"] == c * 100 + k;
                    if (k % 5 == 4) {
                        (ok_id && r["error"]["code"] == "bad_path") ? ++correct : ++wrong;
                        continue;
                    }
                    const double e = r["result"]["results"][0]["energy"].get<double>();
                    (ok_id && e == (narrow ? 6.0 : 7.0)) ? ++correct : ++wrong;
                }
            });
        }
        for (auto& t : clients) {
            t.join();
        }
        zmq::socket_t req = client(ctx, run.server->endpoint());
        CHECK(ask(req, R"({"op":"shutdown"})")["result"]["stopping"] == true);
    }
    run.thread.join();
    run.thread = std::thread([] {}); // the destructor joins again
    CHECK(correct == 160);
    CHECK(wrong == 0);
    CHECK(run.answered == 161);
    CHECK(run.service->shutdown_requested());
}
