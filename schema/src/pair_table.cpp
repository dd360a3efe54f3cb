#include "drumbeat/schema/pair_table.hpp"

#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace drumbeat::schema {

namespace {

std::string pair_name(const std::string& a, const std::string& b) {
    return a <= b ? a + "-" + b : b + "-" + a;
}

} // namespace

PairTable::PairTable(const std::vector<std::string>& species_names)
    : m_species(static_cast<int>(species_names.size())) {
    const std::size_t n = species_names.size();
    if (n * (n + 1) / 2 + n > 255) {
        throw ConfigError("/species",
                          fmt::format("{} species give more than 255 pair types (at most 21)", n));
    }
    for (int a = 0; a < m_species; ++a) {
        for (int b = a; b < m_species; ++b) {
            m_entries.push_back({pair_name(species_names[static_cast<std::size_t>(a)],
                                           species_names[static_cast<std::size_t>(b)]),
                                 a, b});
        }
    }
    for (int a = 0; a < m_species; ++a) {
        m_entries.push_back(
            {species_names[static_cast<std::size_t>(a)] + "-wall", a, kWallSpecies});
    }
}

PairTable PairTable::from_names(std::vector<PairEntry> entries) {
    PairTable table;
    for (std::size_t k = 0; k < entries.size(); ++k) {
        for (std::size_t m = 0; m < k; ++m) {
            if (entries[m].name == entries[k].name) {
                throw SchemaMismatch(fmt::format("pair table names '{}' twice", entries[k].name));
            }
        }
        table.m_species = std::max({table.m_species, entries[k].first + 1, entries[k].second + 1});
    }
    table.m_entries = std::move(entries);
    return table;
}

std::uint8_t PairTable::index(int a, int b) const {
    if (a == kWallSpecies) {
        std::swap(a, b);
    }
    if (a < 0 || a >= m_species || b < kWallSpecies || b >= m_species) {
        throw InternalError(
            fmt::format("pair ({}, {}) outside a table of {} species", a, b, m_species));
    }
    if (b == kWallSpecies) {
        return static_cast<std::uint8_t>(m_species * (m_species + 1) / 2 + a);
    }
    if (b < a) {
        std::swap(a, b);
    }
    // Row a of the upper triangle starts after Σ_{r<a} (n − r) entries.
    const int start = a * m_species - a * (a - 1) / 2;
    return static_cast<std::uint8_t>(start + (b - a));
}

std::optional<std::uint8_t> PairTable::find(std::string_view name) const {
    for (std::size_t k = 0; k < m_entries.size(); ++k) {
        if (m_entries[k].name == name) {
            return static_cast<std::uint8_t>(k);
        }
    }
    // Accept the reversed order of a particle pair ("media-abrasive").
    const auto dash = name.find('-');
    if (dash != std::string_view::npos) {
        const std::string swapped =
            std::string(name.substr(dash + 1)) + "-" + std::string(name.substr(0, dash));
        for (std::size_t k = 0; k < m_entries.size(); ++k) {
            if (m_entries[k].name == swapped && m_entries[k].second != kWallSpecies) {
                return static_cast<std::uint8_t>(k);
            }
        }
    }
    return std::nullopt;
}

} // namespace drumbeat::schema
