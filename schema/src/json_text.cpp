#include "drumbeat/schema/json_text.hpp"

#include "drumbeat/schema/json_reader.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <set>
#include <vector>

namespace drumbeat::schema {

namespace {

using nlohmann::json;

struct DepthScan {
    std::size_t depth = 0;                      ///< the most levels open at once
    std::size_t first_over = std::string::npos; ///< offset of the bracket that passed the limit
};

DepthScan scan_depth(std::string_view text, std::size_t limit) {
    DepthScan out;
    std::size_t open = 0;
    bool in_string = false;
    bool escaped = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (in_string) {
            if (escaped) {
                escaped = false;
            } else if (c == '\\') {
                escaped = true;
            } else if (c == '"') {
                in_string = false;
            }
            continue;
        }
        if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            ++open;
            if (open > out.depth) {
                out.depth = open;
                if (open > limit && out.first_over == std::string::npos) {
                    out.first_over = i;
                }
            }
        } else if ((c == ']' || c == '}') && open > 0) {
            --open;
        }
    }
    return out;
}

/// 1-based line and column of byte `offset` of `text`.
std::pair<std::size_t, std::size_t> line_column(std::string_view text, std::size_t offset) {
    std::size_t line = 1;
    std::size_t col = 1;
    const std::size_t end = std::min(offset, text.size());
    for (std::size_t i = 0; i < end; ++i) {
        if (text[i] == '\n') {
            ++line;
            col = 1;
        } else {
            ++col;
        }
    }
    return {line, col};
}

/// Tracks where the parser is, to name a repeated key by its pointer.
class KeyTracker {
public:
    explicit KeyTracker(std::string_view source) : m_source(source) {}

    void on_event(json::parse_event_t event, const json& parsed) {
        switch (event) {
        case json::parse_event_t::object_start:
            m_frames.emplace_back().is_array = false;
            break;
        case json::parse_event_t::array_start:
            m_frames.emplace_back().is_array = true;
            break;
        case json::parse_event_t::key:
            on_key(parsed.get<std::string>());
            break;
        case json::parse_event_t::object_end:
        case json::parse_event_t::array_end:
            if (!m_frames.empty()) {
                m_frames.pop_back();
            }
            element_done();
            break;
        case json::parse_event_t::value:
            element_done();
            break;
        }
    }

private:
    struct Frame {
        bool is_array = false;
        std::size_t index = 0;
        std::string key;
        std::set<std::string, std::less<>> keys;
    };

    void element_done() {
        if (!m_frames.empty() && m_frames.back().is_array) {
            ++m_frames.back().index;
        }
    }

    void on_key(std::string key) {
        if (m_frames.empty()) {
            return;
        }
        Frame& top = m_frames.back();
        if (top.keys.contains(key)) {
            std::string pointer;
            for (std::size_t k = 0; k + 1 < m_frames.size(); ++k) {
                const Frame& f = m_frames[k];
                pointer += '/';
                pointer += f.is_array ? std::to_string(f.index) : JsonReader::escape(f.key);
            }
            pointer += '/';
            pointer += JsonReader::escape(key);
            throw JsonTextError(
                JsonTextProblem::duplicate_key, JsonReader::printable(pointer),
                JsonReader::printable(fmt::format("{}: duplicate key \"{}\" in one object; "
                                                  "allowed: each key at most once per object",
                                                  m_source, key)));
        }
        top.keys.insert(key);
        top.key = std::move(key);
    }

    std::string_view m_source;
    std::vector<Frame> m_frames;
};

} // namespace

std::size_t json_nesting_depth(std::string_view text) {
    return scan_depth(text, std::string::npos).depth;
}

json parse_json_text(std::string_view text, std::string_view source,
                     const JsonTextOptions& options) {
    const DepthScan scan = scan_depth(text, options.max_depth);
    if (scan.first_over != std::string::npos) {
        const auto [line, col] = line_column(text, scan.first_over);
        throw JsonTextError(
            JsonTextProblem::too_deep, "",
            JsonReader::printable(fmt::format(
                "{}: JSON nested {} levels deep (level {} reached at line "
                "{}, column {}); allowed: at most {} levels of nested "
                "arrays and objects",
                source, scan.depth, options.max_depth + 1, line, col, options.max_depth)));
    }
    try {
        if (!options.reject_duplicate_keys) {
            return json::parse(text.begin(), text.end());
        }
        KeyTracker tracker(source);
        const json::parser_callback_t callback =
            [&tracker](int /*depth*/, json::parse_event_t event, json& parsed) {
                tracker.on_event(event, parsed);
                return true;
            };
        return json::parse(text.begin(), text.end(), callback);
    } catch (const json::parse_error& e) {
        const auto [line, col] = line_column(text, e.byte > 0 ? e.byte - 1 : 0);
        std::string detail = e.what();
        if (const auto p = detail.find("error while parsing"); p != std::string::npos) {
            detail = detail.substr(p);
        }
        std::replace(detail.begin(), detail.end(), '\n', ' ');
        std::replace(detail.begin(), detail.end(), '\r', ' ');
        throw JsonTextError(
            JsonTextProblem::syntax, "",
            JsonReader::printable(fmt::format("{}: not valid JSON at line {}, column {}: {}; "
                                              "allowed: {}",
                                              source, line, col, detail, options.allowed)));
    } catch (const json::exception& e) {
        // a number past the range of a double ("1e309") is out_of_range.406, not a parse_error
        std::string detail = e.what();
        if (const auto p = detail.find("] ");
            detail.starts_with("[json.exception.") && p != std::string::npos) {
            detail.erase(0, p + 2);
        }
        std::replace(detail.begin(), detail.end(), '\n', ' ');
        throw JsonTextError(JsonTextProblem::syntax, "",
                            JsonReader::printable(fmt::format("{}: not valid JSON: {}; allowed: {}",
                                                              source, detail, options.allowed)));
    }
}

} // namespace drumbeat::schema
