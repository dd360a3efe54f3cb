#pragma once
/// @file pair_table.hpp
/// The run's pair table (`/meta/pairs`): every unordered species pair, then every species with
/// the wall. Index k is the value of `/events/pair`.
///
/// Order, for species s_0 … s_{n−1} in scene order: (0,0), (0,1), …, (0,n−1), (1,1), …,
/// (n−1,n−1), then (0,wall), …, (n−1,wall). Names join the two species names in alphabetical
/// order with '-' ("abrasive-media"); wall pairs are "<species>-wall".
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace drumbeat::schema {

inline constexpr int kWallSpecies = -1;

struct PairEntry {
    std::string name;
    int first;  ///< species index
    int second; ///< species index, or kWallSpecies
};

class PairTable {
public:
    PairTable() = default;
    /// Builds the table for these species names (at most 21 species: the index is a u8).
    explicit PairTable(const std::vector<std::string>& species_names);
    /// Rebuilds a table from stored names (as read from a file); checks nothing but uniqueness.
    static PairTable from_names(std::vector<PairEntry> entries);

    [[nodiscard]] std::size_t size() const noexcept { return m_entries.size(); }
    [[nodiscard]] const PairEntry& operator[](std::size_t k) const { return m_entries.at(k); }
    [[nodiscard]] const std::vector<PairEntry>& entries() const noexcept { return m_entries; }
    /// Index of the pair of species a and b (either may be kWallSpecies, not both).
    [[nodiscard]] std::uint8_t index(int a, int b) const;
    /// Index of a pair by name ("media-abrasive" and "abrasive-media" both match); nullopt if none.
    [[nodiscard]] std::optional<std::uint8_t> find(std::string_view name) const;

private:
    std::vector<PairEntry> m_entries;
    int m_species = 0;
};

} // namespace drumbeat::schema
