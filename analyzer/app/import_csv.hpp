#pragma once
/// @file import_csv.hpp
/// The CSV tables of `drumbeat-analyze import` (docs/IMPORT.md): lines starting with '#' and blank
/// lines are skipped, the first other line is the header (column names), every later line one
/// row. Cells are separated by ',' (or ';', or runs of blanks); a cell may be double-quoted
/// ("a,b", "" for a quote). Columns are found by name, after the --column renames. Every error
/// names the file, the line and the column: "events.csv:17: column 'energy': bad value 'x'; …".
#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace drumbeat::analyzer::app {

enum class CsvDelimiter : unsigned char { comma, semicolon, blanks };

/// "comma" | "semicolon" | "blanks" (ConfigError("--delimiter") otherwise).
[[nodiscard]] CsvDelimiter parse_delimiter(const std::string& text);

class CsvTable {
public:
    struct Row {
        std::size_t line = 0; ///< 1-based line number in the file
        std::vector<std::string> cells;
    };

    /// Reads `path` (IoError if it cannot be read; ConfigError naming the line for a row with
    /// another number of cells than the header, or for a file without a header). `renames` maps
    /// a field name to the header that holds it (--column FIELD=HEADER).
    static CsvTable read(const std::filesystem::path& path, CsvDelimiter delimiter,
                         const std::map<std::string, std::string>& renames);

    [[nodiscard]] const std::vector<Row>& rows() const noexcept { return m_rows; }
    [[nodiscard]] const std::string& name() const noexcept { return m_name; }
    /// The column of field `name`, nullopt if absent.
    [[nodiscard]] std::optional<std::size_t> column(std::string_view name) const;
    /// The column of field `name`; ConfigError naming the file and the header otherwise.
    [[nodiscard]] std::size_t require(std::string_view name, std::string_view why) const;
    /// Header names no field asked for (for the "ignored" note).
    [[nodiscard]] std::vector<std::string> unused() const;

    /// The cell as a finite number; ConfigError "FILE:LINE: column 'C': bad value …; allowed: …".
    [[nodiscard]] double number(const Row& row, std::size_t column,
                                std::string_view allowed = "a finite number") const;
    /// The cell as an integer in [lo, hi].
    [[nodiscard]] long long integer(const Row& row, std::size_t column, long long lo,
                                    long long hi) const;
    /// Throws the ConfigError of a bad cell with its own `allowed` text.
    [[noreturn]] void fail(const Row& row, std::size_t column, std::string_view allowed) const;

private:
    std::string m_name; ///< the file as given
    std::vector<std::string> m_header;
    std::vector<Row> m_rows;
    mutable std::vector<bool> m_used;
};

} // namespace drumbeat::analyzer::app
