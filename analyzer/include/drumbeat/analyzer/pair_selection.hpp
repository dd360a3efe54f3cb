#pragma once
/// @file pair_selection.hpp
/// Which pair types an analysis uses (`--pairs abrasive-media,media-wall`, or `all`).
#include "drumbeat/schema/pair_table.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace drumbeat::analyzer {

class PairSelection {
public:
    /// Parses a comma-separated list of pair names of `table` (either order of a particle pair,
    /// "all" for every pair). Throws ConfigError naming `option` and the run's pair names.
    PairSelection(const schema::PairTable& table, std::string_view list,
                  std::string_view option = "--pairs");

    [[nodiscard]] bool contains(std::uint8_t pair) const noexcept { return m_selected[pair]; }
    /// Canonical names of the selected pairs, in table order.
    [[nodiscard]] const std::vector<std::string>& names() const noexcept { return m_names; }

private:
    std::array<bool, 256> m_selected{};
    std::vector<std::string> m_names;
};

} // namespace drumbeat::analyzer
