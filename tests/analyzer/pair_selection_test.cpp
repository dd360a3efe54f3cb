#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/schema/error.hpp"

#include <catch2/catch.hpp>

using namespace drumbeat;

TEST_CASE("PairSelection accepts either order and 'all', rejects unknown names", "[unit]") {
    const schema::PairTable table({"abrasive", "media"});
    // Table order: abrasive-abrasive, abrasive-media, media-media, abrasive-wall, media-wall.
    const analyzer::PairSelection one(table, "media-abrasive");
    CHECK(one.names() == std::vector<std::string>{"abrasive-media"});
    CHECK(one.contains(1));
    CHECK_FALSE(one.contains(0));

    const analyzer::PairSelection two(table, "media-wall, abrasive-abrasive");
    CHECK(two.names() == std::vector<std::string>{"abrasive-abrasive", "media-wall"});

    const analyzer::PairSelection all(table, "all");
    CHECK(all.names().size() == 5);

    CHECK_THROWS_AS(analyzer::PairSelection(table, "media-ore"), ConfigError);
    CHECK_THROWS_WITH(analyzer::PairSelection(table, "media-ore"),
                      Catch::Contains("--pairs") && Catch::Contains("abrasive-media"));
    CHECK_THROWS_AS(analyzer::PairSelection(table, "media-media,"), ConfigError);
}
