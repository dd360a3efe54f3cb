#include "drumbeat/schema/pair_table.hpp"

#include <catch2/catch.hpp>

using drumbeat::schema::kWallSpecies;
using drumbeat::schema::PairTable;

TEST_CASE("PairTable enumerates species pairs then wall pairs with sorted names", "[unit]") {
    const PairTable table({"media", "abrasive", "ore"});
    const std::vector<std::string> expected = {
        "media-media", "abrasive-media", "media-ore", "abrasive-abrasive", "abrasive-ore",
        "ore-ore",     "media-wall",     "abrasive-wall", "ore-wall"};
    REQUIRE(table.size() == expected.size());
    for (std::size_t k = 0; k < expected.size(); ++k) {
        CHECK(table[k].name == expected[k]);
        // index() must agree with the enumeration, in both argument orders.
        CHECK(table.index(table[k].first, table[k].second) == k);
        CHECK(table.index(table[k].second, table[k].first) == k);
    }
    CHECK(table.index(2, kWallSpecies) == 8);
    CHECK(table.find("wall-ore") == std::nullopt); // wall pairs have one spelling only
    CHECK(table.find("ore-abrasive").value() == 4);
}
