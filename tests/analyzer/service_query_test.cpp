// QueryService in-process: answers known by construction (service_test_run.hpp), every kind of
// malformed request, traversal attempts, limits, and the run cache.
#include "drumbeat/analyzer/cached_run.hpp"
#include "drumbeat/analyzer/query_service.hpp"
#include "service_test_run.hpp"
#include "test_paths.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <random>

using namespace drumbeat;
using namespace drumbeat::analyzer;
using nlohmann::json;

namespace {

struct Fixture {
    std::filesystem::path dir = test::fresh_temp_dir("service-query");
    std::filesystem::path data = dir / "data";
    Fixture() {
        std::filesystem::create_directories(data / "sub");
        test::write_service_run(data / "run.h5");
        test::write_service_run(data / "sub" / "other.h5", 2.0f);
        std::ofstream(data / "junk.h5") << "not an hdf5 file";
        std::ofstream(dir / "outside.h5") << "outside the data dir";
        std::filesystem::create_symlink("/etc/passwd", data / "passwd.h5");
        std::filesystem::create_symlink(dir / "outside.h5", data / "escape.h5");
        std::filesystem::create_symlink("run.h5", data / "alias.h5");
        std::filesystem::create_directory_symlink(dir, data / "up");
    }
};

QueryServiceOptions options_for(const std::filesystem::path& data) {
    QueryServiceOptions o;
    o.data_dir = data;
    return o;
}

std::string error_code(QueryService& s, const std::string& request) {
    const json r = s.handle_json(request);
    REQUIRE(r.is_object());
    if (r["ok"] != false) {
        FAIL_CHECK("expected an error for " << request << ", got " << r.dump().substr(0, 300));
        return "";
    }
    CHECK(r["error"]["message"].is_string());
    CHECK_FALSE(r["error"]["message"].get<std::string>().empty());
    return r["error"]["code"].get<std::string>();
}

json result_of(QueryService& s, const json& request) {
    const json r = s.handle_json(request.dump());
    INFO(r.dump().substr(0, 500));
    REQUIRE(r["ok"] == true);
    return r["result"];
}

} // namespace

TEST_CASE("Service rrte answers known by construction", "[integration]") {
    Fixture fx;
    QueryService s(options_for(fx.data));
    json r = result_of(s, {{"op", "rrte"},
                           {"run", "run.h5"},
                           {"grid", {2}},
                           {"window", {{0, 4}}},
                           {"normalize", "none"}});
    REQUIRE(r["results"].size() == 1);
    json m = r["results"][0];
    CHECK(m["events"] == 3);
    CHECK(m["energy"].get<double>() == Approx(7.0).epsilon(1e-12));
    CHECK(m["total_rrte"].get<double>() == Approx(7.0 / (4 * 4.0)).epsilon(1e-12));
    CHECK(m["radial"][0][0].get<double>() == Approx(0.25));
    CHECK(m["radial"][1][1].get<double>() == Approx(0.5));
    CHECK(m["radial"][1][0].get<double>() == Approx(1.0));
    CHECK(m["radial"][0][1].get<double>() == 0.0);
    CHECK(r["cache"] == "miss");

    // Another window and grid on the cached run.
    r = result_of(s, {{"op", "rrte"},
                      {"run", "run.h5"},
                      {"grid", {1, "2x2x2"}},
                      {"window", {{1, 3}, {0, 1}}},
                      {"pairs", {"all"}},
                      {"normalize", "none"}});
    CHECK(r["cache"] == "hit");
    REQUIRE(r["results"].size() == 4); // grid-major: (1,[1,3]) (1,[0,1]) (2,[1,3]) (2,[0,1])
    CHECK(r["results"][0]["energy"].get<double>() == Approx(6.0));
    CHECK(r["results"][0]["radial"][0][0].get<double>() == Approx(6.0 / 2.0));
    CHECK(r["results"][1]["energy"].get<double>() == Approx(1.0));
    CHECK(r["results"][2]["total_rrte"].get<double>() == Approx(6.0 / (4 * 2.0)));

    // Default window = span [0, 4): all pairs 31 J; region normalisation: 4 particles in (0,0).
    r = result_of(s, {{"op", "rrte"}, {"run", "run.h5"}, {"grid", 2}, {"pairs", "all"}});
    m = r["results"][0];
    CHECK(m["window"] == json::array({0.0, 4.0}));
    CHECK(m["energy"].get<double>() == Approx(31.0));
    CHECK(m["normalize"] == "region");
    CHECK(m["radial"][0][0].get<double>() == Approx((1.0 + 8 + 16) / (4.0 * 4.0)));
    CHECK(m["radial"][1][1].is_null()); // no particle there: undefined, not a division by 0
    CHECK(m["frames"] == 4);            // t = 4 is outside [0, 4)
}

TEST_CASE("Service ping, list, info, si, stats", "[integration]") {
    Fixture fx;
    QueryService s(options_for(fx.data));
    CHECK(result_of(s, {{"op", "ping"}, {"id", 7}})["pong"] == true);
    CHECK(s.handle_json(R"({"op":"ping","id":"abc"})")["id"] == "abc");
    const json list = result_of(s, {{"op", "list"}});
    std::vector<std::string> names;
    for (const auto& e : list["runs"]) {
        names.push_back(e["name"]);
    }
    // junk.h5 is listed (a file), the escaping symlinks and up/… are not.
    CHECK(names == std::vector<std::string>{"alias.h5", "junk.h5", "run.h5", "sub/other.h5"});
    const json info = result_of(s, {{"op", "info"}, {"run", "sub/other.h5"}});
    CHECK(info["events"] == 5);
    CHECK(info["frames"] == 5);
    CHECK(info["particles"] == 4);
    CHECK(info["span"] == json::array({0.0, 4.0}));
    CHECK(info["pairs"][1] == "abrasive-media");
    const json si = result_of(s, {{"op", "si"}, {"run", "run.h5"}, {"window", {0, 2}}});
    CHECK(si["frames"].size() == 2); // t = 0 and 1
    CHECK(si["frames"][0]["time"] == 0.0);
    CHECK(si["frames"][1]["time"] == 1.0);
    for (const auto& f : si["frames"]) {
        CHECK((f["si"].is_null() || (f["si"] >= 0.0 && f["si"] <= 1.0)));
    }
    const json st = result_of(s, {{"op", "stats"}});
    CHECK(st["cache"]["entries"] == 2);
    CHECK(st["limits"]["max_grid_n"] == 200);
}

namespace {

/// A run of 600 media and 1200 abrasive (D = 0.2 m, L = 0.4 m) in two frames: t = 0 random
/// along z, t = 1 in ideal bands (media within 0.1 m of either end cap, abrasive between).
void write_band_run(const std::filesystem::path& path) {
    schema::RunMeta m = test::service_meta();
    m.drum_diameter = 0.2;
    m.drum_length = 0.4;
    m.species = {{"abrasive", "abrasive", "ore", 0.005, 2700},
                 {"media", "media", "steel", 0.010, 7800}};
    m.particles = {};
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<std::array<double, 4>> p; // x, y, u_random, u_band
    for (int k = 0; k < 1800; ++k) {
        const bool media = k < 600;
        m.particles.species.push_back(media ? 1 : 0);
        m.particles.radius.push_back(media ? 0.005f : 0.0025f);
        const double r = 0.09 * std::sqrt(u(rng));
        const double th = 6.283185307179586 * u(rng);
        p.push_back({r * std::cos(th), r * std::sin(th), u(rng), u(rng)});
    }
    auto w = schema::RunFileWriter::create(path, m);
    for (int f = 0; f < 2; ++f) {
        schema::Frame fr;
        fr.time = f;
        for (std::size_t k = 0; k < p.size(); ++k) {
            const bool media = k < 600;
            const double b = p[k][3];
            const double z = f == 0  ? 0.4 * p[k][2]
                             : media ? (b < 0.5 ? 0.2 * b : 0.3 + 0.2 * (b - 0.5))
                                     : 0.1 + 0.2 * b;
            fr.position.insert(
                fr.position.end(),
                {static_cast<float>(p[k][0]), static_cast<float>(p[k][1]), static_cast<float>(z)});
        }
        fr.velocity.assign(fr.position.size(), 0.0f);
        w.append_frame(fr);
    }
    w.close(2.0);
}

} // namespace

TEST_CASE("Service si: ideal bands give SI = 1, random positions SI < 0.1", "[integration]") {
    Fixture fx;
    write_band_run(fx.data / "bands.h5");
    QueryService s(options_for(fx.data));
    for (const char* method : {"r1", "r2"}) {
        INFO(method);
        const json si = result_of(s, {{"op", "si"}, {"run", "bands.h5"}, {"method", method}});
        REQUIRE(si["frames"].size() == 2);
        CHECK(si["frames"][0]["si"].get<double>() < 0.1);
        CHECK(si["frames"][1]["si"].get<double>() == Approx(1.0).margin(1e-12));
    }
}

TEST_CASE("Service refuses malformed requests and keeps serving", "[unit]") {
    Fixture fx;
    QueryService s(options_for(fx.data));
    CHECK(error_code(s, "") == "bad_request");
    CHECK(error_code(s, "{") == "bad_request");
    CHECK(error_code(s, "not json") == "bad_request");
    CHECK(error_code(s, "[1,2]") == "bad_request");
    CHECK(error_code(s, "{}") == "bad_request");
    CHECK(error_code(s, R"({"op":5})") == "bad_request");
    CHECK(error_code(s, R"({"op":"nope"})") == "unknown_op");
    CHECK(error_code(s, R"({"op":"ping","extra":1})") == "bad_request");
    CHECK(error_code(s, R"({"op":"ping","id":{"a":1}})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte"})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":5})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","grid":"abc"})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","grid":[0]})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","grid":[2.5]})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","grid":[]})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","grid":[{"n":2,"k":1}]})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","grid":[null]})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","window":"0:1"})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","window":[[1,0]]})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","window":[[0,"1"]]})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","window":[[0,1,2]]})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","window":[[0,100]]})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","pairs":["nope-pair"]})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","pairs":[1]})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","normalize":"x"})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","time_norm":3})") == "bad_request");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","min_particles":0})") == "bad_request");
    CHECK(error_code(s, R"({"op":"si","run":"run.h5","method":"r3"})") == "bad_request");
    CHECK(error_code(s, R"({"op":"si","run":"run.h5","repeats":0})") == "bad_request");
    CHECK(error_code(s, R"({"op":"si","run":"run.h5","seed":-1})") == "bad_request");
    CHECK(error_code(s, R"({"op":"si","run":"run.h5","profile":"yes"})") == "bad_request");
    CHECK(error_code(s, R"({"op":"info","run":"junk.h5"})") == "bad_run");
    CHECK(error_code(s, R"({"op":"info","run":"missing.h5"})") == "not_found");
    CHECK(error_code(s, R"({"op":"info","run":"sub"})") == "not_found");
    CHECK(error_code(s, R"({"op":"shutdown"})") == "forbidden");
    CHECK_FALSE(s.shutdown_requested());
    // Still serving, and the error count says so.
    CHECK(result_of(s, {{"op", "ping"}})["pong"] == true);
    CHECK(result_of(s, {{"op", "stats"}})["errors"].get<int>() >= 30);
}

TEST_CASE("Service keeps runs inside the data directory", "[unit]") {
    Fixture fx;
    QueryService s(options_for(fx.data));
    for (const char* name : {"../outside.h5", "/etc/passwd", "a/../../b", "sub/../run.h5", "..",
                             "passwd.h5", "escape.h5", "up/outside.h5", "sub\\..\\run.h5", ""}) {
        INFO(name);
        const json req = {{"op", "info"}, {"run", name}};
        CHECK(error_code(s, req.dump()) == "bad_path");
    }
    std::string nul = R"({"op":"info","run":"run.h5\u0000x"})";
    CHECK(error_code(s, nul) == "bad_path");
    // The message shows the whole name, the NUL escaped (it used to end the message there).
    CHECK_THAT(s.handle_json(nul)["error"]["message"].get<std::string>(),
               Catch::Matchers::Contains("run 'run.h5\\u0000x': NUL or backslash in the name"));
    CHECK(error_code(s, json{{"op", "info"}, {"run", std::string(2000, 'a')}}.dump()) ==
          "bad_path");
    // A symlink that stays inside is fine, and "./" is harmless.
    CHECK(result_of(s, {{"op", "info"}, {"run", "alias.h5"}})["events"] == 5);
    CHECK(result_of(s, {{"op", "info"}, {"run", "./sub/other.h5"}})["events"] == 5);
}

TEST_CASE("Service limits: grid size, cells, windows, request bytes", "[unit]") {
    Fixture fx;
    QueryService s(options_for(fx.data));
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","grid":[201]})") == "too_large");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","grid":["1000"]})") == "too_large");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","grid":[{"n":10,"axial":5000}]})") ==
          "too_large");
    CHECK(error_code(s, R"({"op":"rrte","run":"run.h5","grid":[1,1,1,1,1,1,1,1,1]})") ==
          "too_large");
    // 200 x 200 x 200 = 8e6 cells is one grid's limit; times 3 windows is over the total.
    CHECK(error_code(s,
                     R"({"op":"rrte","run":"run.h5","grid":[200],"window":[[0,1],[1,2],[2,3]]})") ==
          "too_large");
    json many = json::array();
    for (int k = 0; k < 65; ++k) {
        many.push_back({0.0, 1.0});
    }
    CHECK(error_code(s, json{{"op", "rrte"}, {"run", "run.h5"}, {"window", many}}.dump()) ==
          "too_large");
    CHECK(error_code(s, std::string(70 * 1024, ' ') + R"({"op":"ping"})") == "too_large");
    // 64 windows is allowed.
    many.erase(many.begin());
    CHECK(
        result_of(s, {{"op", "rrte"}, {"run", "run.h5"}, {"grid", 1}, {"window", many}})["results"]
            .size() == 64);
}

TEST_CASE("Service cache reloads a run whose file changed", "[integration]") {
    Fixture fx;
    QueryServiceOptions o = options_for(fx.data);
    QueryService s(o);
    const json q = {{"op", "rrte"}, {"run", "run.h5"}, {"grid", 1}, {"normalize", "none"}};
    CHECK(result_of(s, q)["results"][0]["energy"].get<double>() == Approx(7.0));
    CHECK(result_of(s, q)["cache"] == "hit");
    test::write_service_run(fx.data / "run.h5", 3.0f); // rewritten: new mtime (size may match)
    std::filesystem::last_write_time(fx.data / "run.h5",
                                     std::filesystem::last_write_time(fx.data / "run.h5") +
                                         std::chrono::seconds(2));
    const json r = result_of(s, q);
    CHECK(r["cache"] == "miss");
    CHECK(r["results"][0]["energy"].get<double>() == Approx(21.0));
    CHECK(s.cache_stats().reloads == 1);

    // A budget smaller than one run: refused before loading (too_large, the message names the
    // cache), nothing kept, and the service keeps answering.
    o.cache_bytes = 16;
    QueryService tiny(o);
    const json refused = tiny.handle_json(q.dump());
    CHECK(refused["ok"] == false);
    CHECK(refused["error"]["code"] == "too_large");
    CHECK_THAT(refused["error"]["message"].get<std::string>(),
               Catch::Contains("run.h5") && Catch::Contains("--cache-memory"));
    CHECK(error_code(tiny, q.dump()) == "too_large");
    CHECK(tiny.cache_stats().entries == 0);
    CHECK(tiny.cache_stats().misses == 0);
    CHECK(result_of(tiny, {{"op", "stats"}})["requests"].get<int>() >= 2);

    // A budget of one run and a half: the second run evicts the first (least recently used).
    test::write_service_run(fx.data / "other.h5", 1.0f);
    const std::size_t one = CachedRun::bytes_needed(fx.data / "run.h5");
    o.cache_bytes = one + one / 2;
    QueryService lru(o);
    json other = q;
    other["run"] = "other.h5";
    CHECK(result_of(lru, q)["cache"] == "miss");
    CHECK(result_of(lru, q)["cache"] == "hit");
    CHECK(result_of(lru, other)["cache"] == "miss");
    CHECK(lru.cache_stats().evictions == 1);
    CHECK(lru.cache_stats().entries == 1);
    CHECK(result_of(lru, q)["cache"] == "miss");
}
