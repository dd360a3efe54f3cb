// serve --bind tcp://localhost:PORT (docs/SERVICE_PROTOCOL.md §1): documented as loopback, it
// failed with "No such device" (ZeroMQ binds addresses and interface names, not host names).
// The bind rule itself is StreamEndpoint::check_bind (tests/recorder/stream_stop_test.cpp).
#include "drumbeat/analyzer/query_server.hpp"
#include "drumbeat/schema/error.hpp"
#include "service_test_run.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <fstream>
#include <thread>
#include <zmq.hpp>

using namespace drumbeat;
using namespace drumbeat::analyzer;

TEST_CASE("QueryServer binds tcp://localhost as 127.0.0.1 and answers on it", "[integration]") {
    const auto data = test::fresh_temp_dir("service-localhost");
    test::write_service_run(data / "run.h5");
    QueryServiceOptions o;
    o.data_dir = data;
    QueryService service(o);
    QueryServerOptions so;
    so.bind = "tcp://localhost:*";
    so.poll = std::chrono::milliseconds(20);
    QueryServer server(service, so);
    CHECK_THAT(server.endpoint(), Catch::StartsWith("tcp://127.0.0.1:"));
    std::thread thread([&] { (void)server.serve(); });
    {
        zmq::context_t ctx(1);
        zmq::socket_t req(ctx, zmq::socket_type::req);
        req.set(zmq::sockopt::rcvtimeo, 10000);
        req.set(zmq::sockopt::linger, 0);
        const std::string& ep = server.endpoint();
        req.connect("tcp://localhost" + ep.substr(ep.rfind(':')));
        const std::string request = R"({"op": "list"})";
        req.send(zmq::buffer(request), zmq::send_flags::none);
        zmq::message_t reply;
        REQUIRE(req.recv(reply, zmq::recv_flags::none));
        CHECK_THAT(reply.to_string(), Catch::Contains("run"));
    }
    server.stop();
    thread.join();
    CHECK_THROWS_WITH(QueryServer(service, {"tcp://0.0.0.0:*", false}),
                      Catch::StartsWith("--bind: 'tcp://0.0.0.0:*' is reachable from other "
                                        "machines") &&
                          Catch::Contains("--allow-remote"));
    std::filesystem::remove_all(data);
}

TEST_CASE("QueryServer on ipc removes its socket file and keeps a file it did not make",
          "[integration]") {
    const auto data = test::fresh_temp_dir("service-ipc-file");
    test::write_service_run(data / "run.h5");
    QueryServiceOptions o;
    o.data_dir = data;
    QueryService service(o);
    const auto socket = data / "serve.ipc";
    {
        QueryServer server(service,
                           {"ipc://" + socket.string(), false, std::chrono::milliseconds(20)});
        CHECK(std::filesystem::is_socket(socket));
        std::thread thread([&] { (void)server.serve(); });
        server.stop();
        thread.join();
    }
    CHECK_FALSE(std::filesystem::exists(std::filesystem::symlink_status(socket)));
    // libzmq unlinked a file there and bound its socket in its place.
    { std::ofstream(data / "notes.txt") << "keep me"; }
    CHECK_THROWS_WITH(QueryServer(service, {"ipc://" + (data / "notes.txt").string(), false}),
                      Catch::Contains("exists and is a regular file, not a socket"));
    std::ifstream in(data / "notes.txt");
    std::string text;
    std::getline(in, text);
    CHECK(text == "keep me");
    std::filesystem::remove_all(data);
}
