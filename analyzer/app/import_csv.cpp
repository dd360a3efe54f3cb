#include "import_csv.hpp"

#include "drumbeat/schema/error.hpp"

#include <charconv>
#include <cmath>
#include <fmt/format.h>
#include <fstream>

namespace drumbeat::analyzer::app {

namespace {

std::string trim(std::string_view s) {
    const auto a = s.find_first_not_of(" \t\r");
    if (a == std::string_view::npos) {
        return {};
    }
    const auto b = s.find_last_not_of(" \t\r");
    return std::string(s.substr(a, b - a + 1));
}

/// Splits one line; nullopt for an unterminated quote.
std::optional<std::vector<std::string>> split(std::string_view line, CsvDelimiter d) {
    std::vector<std::string> cells;
    if (d == CsvDelimiter::blanks) {
        std::size_t k = 0;
        while (k < line.size()) {
            while (k < line.size() && (line[k] == ' ' || line[k] == '\t' || line[k] == '\r')) {
                ++k;
            }
            const auto start = k;
            while (k < line.size() && line[k] != ' ' && line[k] != '\t' && line[k] != '\r') {
                ++k;
            }
            if (k > start) {
                cells.emplace_back(line.substr(start, k - start));
            }
        }
        return cells;
    }
    const char sep = d == CsvDelimiter::comma ? ',' : ';';
    std::string cell;
    bool quoted = false;
    bool was_quoted = false;
    for (std::size_t k = 0; k < line.size(); ++k) {
        const char c = line[k];
        if (quoted) {
            if (c == '"' && k + 1 < line.size() && line[k + 1] == '"') {
                cell += '"';
                ++k;
            } else if (c == '"') {
                quoted = false;
            } else {
                cell += c;
            }
        } else if (c == '"') {
            quoted = true;
            was_quoted = true;
        } else if (c == sep) {
            cells.push_back(was_quoted ? cell : trim(cell));
            cell.clear();
            was_quoted = false;
        } else {
            cell += c;
        }
    }
    if (quoted) {
        return std::nullopt;
    }
    cells.push_back(was_quoted ? cell : trim(cell));
    return cells;
}

bool skipped(std::string_view line) {
    const auto t = trim(line);
    return t.empty() || t.front() == '#';
}

} // namespace

CsvDelimiter parse_delimiter(const std::string& text) {
    if (text == "comma") {
        return CsvDelimiter::comma;
    }
    if (text == "semicolon") {
        return CsvDelimiter::semicolon;
    }
    if (text == "blanks") {
        return CsvDelimiter::blanks;
    }
    throw ConfigError(
        "--delimiter",
        fmt::format("unknown delimiter '{}'; allowed: comma, semicolon, blanks", text));
}

CsvTable CsvTable::read(const std::filesystem::path& path, CsvDelimiter delimiter,
                        const std::map<std::string, std::string>& renames) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw IoError(fmt::format("cannot read {}", path.string()));
    }
    CsvTable t;
    t.m_name = path.string();
    std::string line;
    std::size_t number = 0;
    bool header = false;
    while (std::getline(in, line)) {
        ++number;
        if (skipped(line)) {
            continue;
        }
        auto cells = split(line, delimiter);
        if (!cells) {
            throw ConfigError(fmt::format("{}:{}", t.m_name, number),
                              "unterminated quote; allowed: \"text\" with \"\" for a quote");
        }
        if (!header) {
            t.m_header = std::move(*cells);
            header = true;
            continue;
        }
        if (cells->size() != t.m_header.size()) {
            throw ConfigError(fmt::format("{}:{}", t.m_name, number),
                              fmt::format("{} cells; allowed: {}, one per header column",
                                          cells->size(), t.m_header.size()));
        }
        t.m_rows.push_back({number, std::move(*cells)});
    }
    if (in.bad()) {
        throw IoError(fmt::format("cannot read {} (line {})", path.string(), number + 1));
    }
    if (!header) {
        throw ConfigError(t.m_name, "no header line; allowed: a first line of column names "
                                    "(docs/IMPORT.md)");
    }
    // Field names: the header's, or the field a --column rename gives it.
    for (auto& h : t.m_header) {
        for (const auto& [field, source] : renames) {
            if (h == source) {
                h = field;
            }
        }
    }
    t.m_used.assign(t.m_header.size(), false);
    return t;
}

std::optional<std::size_t> CsvTable::column(std::string_view name) const {
    for (std::size_t k = 0; k < m_header.size(); ++k) {
        if (m_header[k] == name) {
            m_used[k] = true;
            return k;
        }
    }
    return std::nullopt;
}

std::size_t CsvTable::require(std::string_view name, std::string_view why) const {
    if (const auto c = column(name)) {
        return *c;
    }
    std::string header;
    for (const auto& h : m_header) {
        header += (header.empty() ? "" : ", ") + h;
    }
    throw ConfigError(m_name, fmt::format("no column '{}' ({}); the header has: {} (rename one "
                                          "with --column {}=HEADER)",
                                          name, why, header, name));
}

std::vector<std::string> CsvTable::unused() const {
    std::vector<std::string> out;
    for (std::size_t k = 0; k < m_header.size(); ++k) {
        if (!m_used[k]) {
            out.push_back(m_header[k]);
        }
    }
    return out;
}

void CsvTable::fail(const Row& row, std::size_t column, std::string_view allowed) const {
    throw ConfigError(fmt::format("{}:{}", m_name, row.line),
                      fmt::format("column '{}': bad value '{}'; allowed: {}",
                                  printable(m_header.at(column)), printable(row.cells.at(column)),
                                  allowed));
}

double CsvTable::number(const Row& row, std::size_t column, std::string_view allowed) const {
    const auto& s = row.cells.at(column);
    double v = 0.0;
    const char* end = s.data() + s.size();
    const char* begin = s.data() + (!s.empty() && s.front() == '+' ? 1 : 0);
    const auto r = std::from_chars(begin, end, v);
    if (s.empty() || r.ec != std::errc() || r.ptr != end || !std::isfinite(v)) {
        fail(row, column, allowed);
    }
    return v;
}

long long CsvTable::integer(const Row& row, std::size_t column, long long lo, long long hi) const {
    const auto& s = row.cells.at(column);
    long long v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || v < lo || v > hi) {
        fail(row, column, fmt::format("an integer in {}..{}", lo, hi));
    }
    return v;
}

} // namespace drumbeat::analyzer::app
