#include "drumbeat/analyzer/pair_selection.hpp"

#include "drumbeat/schema/error.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace drumbeat::analyzer {

namespace {

std::string_view trim(std::string_view s) {
    while (!s.empty() && s.front() == ' ') {
        s.remove_prefix(1);
    }
    while (!s.empty() && s.back() == ' ') {
        s.remove_suffix(1);
    }
    return s;
}

} // namespace

PairSelection::PairSelection(const schema::PairTable& table, std::string_view list,
                             std::string_view option) {
    std::vector<std::string> known;
    for (const auto& entry : table.entries()) {
        known.push_back(entry.name);
    }
    std::size_t start = 0;
    while (start <= list.size()) {
        const std::size_t comma = std::min(list.find(',', start), list.size());
        const std::string_view item = trim(list.substr(start, comma - start));
        start = comma + 1;
        if (item.empty()) {
            throw ConfigError(std::string(option),
                              fmt::format("empty pair name in '{}'; this run has: {}", list,
                                          fmt::join(known, ", ")));
        }
        if (item == "all") {
            for (std::size_t k = 0; k < table.size(); ++k) {
                m_selected[k] = true;
            }
            continue;
        }
        const auto index = table.find(item);
        if (!index) {
            throw ConfigError(std::string(option),
                              fmt::format("unknown pair '{}'; this run has: {} (or 'all')", item,
                                          fmt::join(known, ", ")));
        }
        m_selected[*index] = true;
    }
    for (std::size_t k = 0; k < table.size(); ++k) {
        if (m_selected[k]) {
            m_names.push_back(table[k].name);
        }
    }
}

} // namespace drumbeat::analyzer
