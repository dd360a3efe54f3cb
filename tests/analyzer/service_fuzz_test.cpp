// Fuzzing the query service's request parser in-process (no socket): mutated JSON requests
// (tests/support/fuzz_mutator.hpp, fixed seed) into QueryService::handle must each give a
// well-formed reply — an error reply with a documented code and a message, or a valid result —
// and never crash, hang or throw. CI runs a bounded count in a few seconds; a developer runs
// more with DRUMBEAT_FUZZ_ITERATIONS=200000 build/tests/drumbeat_analyzer_tests "[fuzz]".
#include "drumbeat/analyzer/query_service.hpp"
#include "drumbeat/schema/json_text.hpp"
#include "fuzz_mutator.hpp"
#include "service_test_run.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <chrono>
#include <set>

using namespace drumbeat;
using namespace drumbeat::analyzer;
using nlohmann::json;

namespace {

QueryServiceOptions fuzz_options(const std::filesystem::path& data) {
    QueryServiceOptions o;
    o.data_dir = data;
    o.limits.max_request_bytes = 1u << 20; // let the deep and long inputs reach the parser
    return o;
}

/// Valid requests of every op, the seeds of the mutations.
const std::vector<std::string>& corpus() {
    static const std::vector<std::string> c{
        R"({"op": "ping", "id": 1})",
        R"({"op": "list"})",
        R"({"op": "info", "run": "run.h5"})",
        R"({"op": "stats", "id": "s"})",
        R"({"op": "rrte", "run": "run.h5", "grid": [2, "4x4x2", {"n": 3, "axial": 2}], "window": [[0, 2], [1, 4]], "pairs": ["abrasive-media", "media-wall"], "normalize": "run", "time_norm": "frames", "min_particles": 0.5})",
        R"({"op": "rrte", "run": "run.h5", "grid": {"n": 4, "kind": "cylindrical", "n_theta": 8}, "window": [0.5, 3.5], "pairs": "all"})",
        R"({"op": "si", "run": "run.h5", "grid": 4, "window": [0, 4], "method": "r2", "repeats": 3, "seed": 7, "mix_zero": false, "profile": true})",
        R"({"op": "shutdown"})",
    };
    return c;
}

/// Checks one reply: a JSON object with ok; an error with a documented code and a message, or a
/// result. Returns the code ("" for ok).
std::string check_reply(const std::string& request, const std::string& reply) {
    static const std::set<std::string> codes{"bad_request", "unknown_op", "bad_path",  "not_found",
                                             "bad_run",     "too_large",  "forbidden", "internal"};
    INFO("request: " << request.substr(0, 300) << "\nreply: " << reply.substr(0, 300));
    const json r = json::parse(reply, nullptr, false);
    REQUIRE(r.is_object());
    REQUIRE(r.contains("ok"));
    REQUIRE(r["ok"].is_boolean());
    if (r["ok"] == true) {
        REQUIRE(r.contains("result"));
        return "";
    }
    REQUIRE(r["error"]["code"].is_string());
    const auto code = r["error"]["code"].get<std::string>();
    CHECK(codes.count(code) == 1);
    CHECK(code != "internal"); // a mutated request is the client's fault, never a bug's
    REQUIRE(r["error"]["message"].is_string());
    CHECK_FALSE(r["error"]["message"].get<std::string>().empty());
    return code;
}

} // namespace

TEST_CASE("Service request parser survives mutated requests", "[integration][fuzz]") {
    const auto data = test::fresh_temp_dir("service-fuzz") / "data";
    std::filesystem::create_directories(data);
    test::write_service_run(data / "run.h5");
    QueryService service(fuzz_options(data));
    for (const auto& request : corpus()) {
        check_reply(request, service.handle(request)); // the seeds themselves are answered
    }
    test::FuzzMutator mutator(20261218);
    const std::size_t iterations = test::fuzz_iterations(3000);
    std::size_t ok = 0;
    std::size_t errors = 0;
    double slowest = 0.0;
    for (std::size_t k = 0; k < iterations; ++k) {
        const std::string& seed = corpus()[mutator.pick(0, corpus().size() - 1)];
        const std::string request = mutator.mutate(seed, 4);
        const auto t0 = std::chrono::steady_clock::now();
        std::string reply;
        try {
            reply = service.handle(request);
        } catch (const std::exception& e) {
            FAIL("handle threw on request " << k << ": " << e.what() << "\n"
                                            << request.substr(0, 300));
        }
        slowest = std::max(
            slowest, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        (check_reply(request, reply).empty() ? ok : errors)++;
    }
    INFO("ok " << ok << ", errors " << errors << ", slowest " << slowest << " s");
    CHECK(ok + errors == iterations);
    CHECK(errors > iterations / 2); // the mutations do reach the checks
    CHECK(slowest < 5.0);           // no request hangs the service
    CHECK(check_reply("ping", service.handle(R"({"op": "ping"})")).empty()); // still serving
}

TEST_CASE("Service refuses a deeply nested request and keeps serving", "[unit]") {
    const auto data = test::fresh_temp_dir("service-deep") / "data";
    std::filesystem::create_directories(data);
    QueryService service(fuzz_options(data)); // --max-request-bytes raised to 1 MiB
    for (const std::string& open : {std::string("["), std::string("{\"a\":")}) {
        std::string deep = R"({"op": "ping", "x": )";
        for (int k = 0; k < 100'000; ++k) {
            deep += open;
        }
        for (int k = 0; k < 100'000; ++k) {
            deep += open == "[" ? "]" : "}";
        }
        deep += "}";
        const json r = json::parse(service.handle(deep));
        CHECK(r["ok"] == false);
        CHECK(r["error"]["code"] == "bad_request");
        CHECK(r["error"]["message"].get<std::string>().find("nested") != std::string::npos);
    }
    CHECK(json::parse(service.handle(R"({"op": "ping"})"))["ok"] == true);
    // At the limit (64 levels) a request still parses and is judged on its fields.
    std::string at_limit =
        R"({"op": "ping", "x": )" + std::string(62, '[') + std::string(62, ']') + "}";
    const json r = json::parse(service.handle(at_limit));
    CHECK(r["error"]["message"].get<std::string>().find("unknown field 'x'") != std::string::npos);
}

TEST_CASE("Service refuses a request with a duplicate key", "[unit]") {
    const auto data = test::fresh_temp_dir("service-dup") / "data";
    std::filesystem::create_directories(data);
    QueryService service(fuzz_options(data));
    const json r = json::parse(service.handle(R"({"op": "ping", "op": "shutdown"})"));
    CHECK(r["ok"] == false);
    CHECK(r["error"]["code"] == "bad_request");
    CHECK(r["error"]["message"].get<std::string>().find("duplicate key") != std::string::npos);
}
