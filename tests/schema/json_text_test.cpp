// parse_json_text: nesting-depth limit, duplicate keys, one-line syntax errors.
#include "drumbeat/schema/json_text.hpp"

#include <catch2/catch.hpp>
#include <string>

using namespace drumbeat::schema;

namespace {

std::string nested(std::size_t depth, char open = '[', char close = ']') {
    return std::string(depth, open) + std::string(depth, close);
}

JsonTextError error_of(const std::string& text, const JsonTextOptions& o = {}) {
    try {
        (void)parse_json_text(text, "in.json", o);
    } catch (const JsonTextError& e) {
        return e;
    }
    FAIL("no JsonTextError for " << text.substr(0, 80));
    throw;
}

} // namespace

TEST_CASE("json text: nesting up to the limit parses, one level more is refused", "[unit]") {
    CHECK(parse_json_text(nested(kMaxJsonDepth), "in.json").is_array());
    const auto e = error_of(nested(kMaxJsonDepth + 1));
    CHECK(e.problem() == JsonTextProblem::too_deep);
    CHECK(e.pointer().empty());
    CHECK(std::string(e.what()) ==
          "in.json: JSON nested 65 levels deep (level 65 reached at line 1, column 65); allowed: "
          "at most 64 levels of nested arrays and objects");
}

TEST_CASE("json text: 100000 levels are refused without a crash, naming the depth", "[unit]") {
    const auto e = error_of(nested(100000));
    CHECK(e.problem() == JsonTextProblem::too_deep);
    CHECK_THAT(e.what(), Catch::Contains("nested 100000 levels deep") &&
                             Catch::Contains("at most 64 levels"));
    std::string objects;
    for (int k = 0; k < 100000; ++k) {
        objects += "{\"a\":";
    }
    CHECK(error_of(objects + "1" + std::string(100000, '}')).problem() ==
          JsonTextProblem::too_deep);
    // unbalanced: still refused by depth before the parser sees it
    CHECK(error_of(std::string(100000, '[')).problem() == JsonTextProblem::too_deep);
}

TEST_CASE("json text: brackets inside strings do not count", "[unit]") {
    const std::string text = "{\"a\": \"" + std::string(1000, '[') + "\\\"{{{\"}";
    CHECK(json_nesting_depth(text) == 1);
    CHECK(parse_json_text(text, "in.json")["a"].get<std::string>().size() == 1004);
}

TEST_CASE("json text: the limit is an option", "[unit]") {
    JsonTextOptions o;
    o.max_depth = 2;
    CHECK_NOTHROW(parse_json_text("{\"a\": [1]}", "in.json", o));
    CHECK(error_of("{\"a\": [[1]]}", o).problem() == JsonTextProblem::too_deep);
    o.max_depth = 0;
    CHECK(parse_json_text("12", "in.json", o) == 12);
}

TEST_CASE("json text: a repeated key is refused with its pointer", "[unit]") {
    const auto e = error_of(R"({"drum": {"diameter": 1, "length": 2, "diameter": 3}})");
    CHECK(e.problem() == JsonTextProblem::duplicate_key);
    CHECK(e.pointer() == "/drum/diameter");
    CHECK(std::string(e.what()) == "/drum/diameter: in.json: duplicate key \"diameter\" in one "
                                   "object; allowed: each key at most once per object");
    const auto in_array = error_of(R"({"s": [{"a": 1}, {"b": [0, {}]}, {"c": 1, "c": 2}]})");
    CHECK(in_array.pointer() == "/s/2/c");
    const auto escaped = error_of(R"({"a/b": {"~": 1, "~": 1}})");
    CHECK(escaped.pointer() == "/a~1b/~0");
    // the same key in two objects is fine
    CHECK_NOTHROW(parse_json_text(R"([{"a": 1}, {"a": 2}, {"x": {"a": 3}, "a": 4}])", "in.json"));
    JsonTextOptions o;
    o.reject_duplicate_keys = false;
    CHECK(parse_json_text(R"({"a": 1, "a": 2})", "in.json", o)["a"] == 2);
}

TEST_CASE("json text: a syntax error is one line with line and column", "[unit]") {
    JsonTextOptions o;
    o.allowed = "a scene";
    const auto e = error_of("{\n  \"a\": 1,\n  \"b\": ]\n}", o);
    CHECK(e.problem() == JsonTextProblem::syntax);
    const std::string what = e.what();
    CHECK(what.find('\n') == std::string::npos);
    CHECK_THAT(what, Catch::StartsWith("in.json: not valid JSON at line 3, column 8: ") &&
                         Catch::EndsWith("; allowed: a scene"));
    CHECK(error_of("").problem() == JsonTextProblem::syntax);
}

TEST_CASE("json text: a number past the range of a double is a syntax error", "[unit]") {
    const auto e = error_of(R"({"a": 1e309})");
    CHECK(e.problem() == JsonTextProblem::syntax);
    CHECK(std::string(e.what()) == "in.json: not valid JSON: number overflow parsing '1e309'; "
                                   "allowed: valid JSON (RFC 8259)");
}
