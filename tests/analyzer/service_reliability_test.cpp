// QueryService in-process on what a careless or hostile client sends and on runs that are not
// whole: messages name request fields (never command-line options), huge integers print as
// given, incomplete runs say "complete": false, corrupt runs are bad_run.
#include "corrupt_runs.hpp"
#include "drumbeat/analyzer/query_service.hpp"
#include "service_test_run.hpp"
#include "test_paths.hpp"

#include <algorithm>
#include <catch2/catch.hpp>

using namespace drumbeat;
using namespace drumbeat::analyzer;
using nlohmann::json;

namespace {

struct Fixture {
    std::filesystem::path data = test::fresh_temp_dir("service-reliability") / "data";
    Fixture() {
        std::filesystem::create_directories(data);
        test::write_service_run(data / "run.h5");
        test::write_service_run(data / "killed.h5");
        test::mark_incomplete(data / "killed.h5");
        test::write_service_run(data / "corrupt.h5");
        test::poke(data / "corrupt.h5", "/events/energy", 2, -140.8f, H5T_NATIVE_FLOAT);
    }
    QueryService service() const {
        QueryServiceOptions o;
        o.data_dir = data;
        return QueryService(o);
    }
};

json error_of(QueryService& s, const json& request) {
    const json r = s.handle_json(request.dump());
    INFO(r.dump().substr(0, 500));
    REQUIRE(r["ok"] == false);
    return r["error"];
}

json result_of(QueryService& s, const json& request) {
    const json r = s.handle_json(request.dump());
    INFO(r.dump().substr(0, 500));
    REQUIRE(r["ok"] == true);
    return r["result"];
}

} // namespace

TEST_CASE("Service prints a grid of 2^63 as given, not as a negative number", "[unit]") {
    Fixture fx;
    auto s = fx.service();
    const json big = json::parse("9223372036854775808");
    for (const json& request :
         {json{{"op", "rrte"}, {"run", "run.h5"}, {"grid", big}},
          json{{"op", "rrte"}, {"run", "run.h5"}, {"grid", {{"n", 4}, {"axial", big}}}},
          json{{"op", "si"}, {"run", "run.h5"}, {"repeats", big}}}) {
        const json e = error_of(s, request);
        const auto message = e["message"].get<std::string>();
        INFO(message);
        CHECK(e["code"] == "too_large");
        CHECK(message.find("9223372036854775808") != std::string::npos);
        CHECK(message.find("-9223372036854775808") == std::string::npos);
    }
}

TEST_CASE("Service messages name request fields, not command-line options", "[unit]") {
    Fixture fx;
    auto s = fx.service();
    const auto message_of = [&](const json& request) {
        const json e = error_of(s, request);
        CHECK(e["code"] == "bad_request");
        const auto m = e["message"].get<std::string>();
        INFO(m);
        CHECK(m.find("--") == std::string::npos);
        return m;
    };
    CHECK(message_of({{"op", "rrte"}, {"run", "run.h5"}, {"window", {5, 6}}})
              .rfind("/window: [5, 6] lies outside run 'run.h5'", 0) == 0);
    CHECK(message_of({{"op", "rrte"}, {"run", "run.h5"}, {"window", {{0, 1}, {5, 6}}}})
              .rfind("/window/1: ", 0) == 0);
    CHECK(message_of({{"op", "rrte"}, {"run", "run.h5"}, {"pairs", "nope"}}).rfind("/pairs: ", 0) ==
          0);
    CHECK(
        message_of({{"op", "rrte"}, {"run", "run.h5"}, {"grid", "3x4x5"}}).rfind("/grid/0: ", 0) ==
        0);
    CHECK(message_of({{"op", "rrte"}, {"run", "run.h5"}, {"normalize", "x"}})
              .rfind("/normalize: ", 0) == 0);
}

TEST_CASE("Service replies on an incomplete run say complete: false", "[unit]") {
    Fixture fx;
    auto s = fx.service();
    for (const char* op : {"rrte", "si", "info"}) {
        INFO(op);
        const json whole = result_of(s, {{"op", op}, {"run", "run.h5"}});
        CHECK(whole["complete"] == true);
        const json killed = result_of(s, {{"op", op}, {"run", "killed.h5"}});
        CHECK(killed["complete"] == false);
        if (std::string(op) != "info") {
            const auto incomplete_warnings = [](const json& warnings) {
                return std::count_if(warnings.begin(), warnings.end(), [](const json& w) {
                    return w.get<std::string>().find("is incomplete") != std::string::npos;
                });
            };
            CHECK(incomplete_warnings(whole["warnings"]) == 0);
            CHECK(incomplete_warnings(killed["warnings"]) == 1);
        }
    }
}

TEST_CASE("Service refuses a corrupt run as bad_run naming the dataset and row", "[unit]") {
    Fixture fx;
    auto s = fx.service();
    const json e = error_of(s, {{"op", "rrte"}, {"run", "corrupt.h5"}});
    CHECK(e["code"] == "bad_run");
    CHECK(e["message"].get<std::string>().find("/events/energy row 2") != std::string::npos);
    CHECK(result_of(s, {{"op", "ping"}})["pong"] == true); // and keeps serving
}
