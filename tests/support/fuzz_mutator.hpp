#pragma once
/// @file fuzz_mutator.hpp
/// FuzzMutator: deterministic mutations of JSON text (and of any byte string) for the fuzz tests
/// of the parsers that face the outside: byte flips, truncations, deep nesting, huge and tiny
/// numbers, duplicate keys, values of the wrong type, dropped and spliced values.
///
/// The JSON-aware mutations find value spans with a small iterative scanner (no recursion, so a
/// mutated input of any depth is fine); on text that is not JSON they fall back to byte flips.
/// fuzz_iterations() reads DRUMBEAT_FUZZ_ITERATIONS so that a developer can run a long campaign:
///   DRUMBEAT_FUZZ_ITERATIONS=200000 build/tests/drumbeat_schema_tests "[fuzz]"
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace drumbeat::test {

/// The iteration count of a fuzz test: DRUMBEAT_FUZZ_ITERATIONS when set to a positive number,
/// else `ci_default` (sized to run in a few seconds in CI).
inline std::size_t fuzz_iterations(std::size_t ci_default) {
    if (const char* env = std::getenv("DRUMBEAT_FUZZ_ITERATIONS")) {
        char* end = nullptr;
        const unsigned long long n = std::strtoull(env, &end, 10);
        if (end != env && *end == '\0' && n > 0) {
            return static_cast<std::size_t>(n);
        }
    }
    return ci_default;
}

class FuzzMutator {
public:
    /// A half-open byte range [begin, end) of `text`.
    struct Span {
        std::size_t begin = 0;
        std::size_t end = 0;
    };
    /// Where the values, the numbers and the object members (key through value) of a JSON text
    /// are.
    struct Layout {
        std::vector<Span> values;
        std::vector<Span> numbers;
        std::vector<Span> members;
    };

    explicit FuzzMutator(std::uint64_t seed) : m_rng(seed) {}

    std::mt19937_64& rng() { return m_rng; }

    /// A uniform integer in [lo, hi].
    std::size_t pick(std::size_t lo, std::size_t hi) {
        return std::uniform_int_distribution<std::size_t>(lo, hi)(m_rng);
    }

    /// One to `rounds` random mutations of `input`.
    std::string mutate(std::string input, std::size_t rounds = 3) {
        const std::size_t n = pick(1, std::max<std::size_t>(rounds, 1));
        for (std::size_t k = 0; k < n; ++k) {
            input = mutate_once(std::move(input));
        }
        return input;
    }

    std::string mutate_once(std::string s) {
        switch (pick(0, 8)) {
        case 0:
            return flip_bytes(std::move(s));
        case 1:
            return truncate(std::move(s));
        case 2:
            return deep_nesting(std::move(s));
        case 3:
            return huge_number(std::move(s));
        case 4:
            return duplicate_key(std::move(s));
        case 5:
            return wrong_type(std::move(s));
        case 6:
            return drop_value(std::move(s));
        case 7:
            return splice_value(std::move(s));
        default:
            return insert_structural(std::move(s));
        }
    }

    /// 1 to 8 bytes set to a random byte or xor'ed with a random bit.
    std::string flip_bytes(std::string s) {
        if (s.empty()) {
            return "\xff";
        }
        const std::size_t n = pick(1, 8);
        for (std::size_t k = 0; k < n; ++k) {
            char& c = s[pick(0, s.size() - 1)];
            c = pick(0, 1) ? static_cast<char>(pick(0, 255))
                           : static_cast<char>(c ^ (1 << pick(0, 7)));
        }
        return s;
    }

    /// Cut at a random position (possibly to nothing).
    std::string truncate(std::string s) {
        s.resize(s.empty() ? 0 : pick(0, s.size() - 1));
        return s;
    }

    /// A random value wrapped in many arrays or objects: just past a typical limit, far past it,
    /// or deep enough to overflow a recursive walk.
    std::string deep_nesting(std::string s) {
        static constexpr std::size_t depths[] = {63, 64, 65, 200, 5000, 100000};
        const std::size_t depth = depths[pick(0, std::size(depths) - 1)];
        const bool objects = pick(0, 1) == 1;
        std::string open;
        std::string close;
        for (std::size_t k = 0; k < depth; ++k) {
            open += objects ? "{\"a\":" : "[";
            close += objects ? "}" : "]";
        }
        const Layout l = layout(s);
        if (l.values.empty() || pick(0, 3) == 0) {
            return open + (pick(0, 1) ? s : std::string("1")) + close;
        }
        const Span v = l.values[pick(0, l.values.size() - 1)];
        return s.substr(0, v.begin) + open + s.substr(v.begin, v.end - v.begin) + close +
               s.substr(v.end);
    }

    /// A number replaced by one that is huge, tiny, out of every integer range or not finite.
    std::string huge_number(std::string s) {
        static constexpr std::string_view numbers[] = {"1e308",
                                                       "1e309",
                                                       "-1e309",
                                                       "1e300",
                                                       "1e-300",
                                                       "4.9e-324",
                                                       "1e-24",
                                                       "-0",
                                                       "0",
                                                       "1e6",
                                                       "1e-5",
                                                       "99999999999999999999",
                                                       "18446744073709551616",
                                                       "-9223372036854775809",
                                                       "123456789012345678901234567890.5",
                                                       "1e100000",
                                                       "-1",
                                                       "0.5",
                                                       "2147483648",
                                                       "4294967296"};
        const Layout l = layout(s);
        const auto& spans = l.numbers.empty() ? l.values : l.numbers;
        if (spans.empty()) {
            return flip_bytes(std::move(s));
        }
        return replace(s, spans[pick(0, spans.size() - 1)],
                       numbers[pick(0, std::size(numbers) - 1)]);
    }

    /// An object member repeated right after itself (same key, same or another value).
    std::string duplicate_key(std::string s) {
        const Layout l = layout(s);
        if (l.members.empty()) {
            return flip_bytes(std::move(s));
        }
        const Span m = l.members[pick(0, l.members.size() - 1)];
        std::string member = s.substr(m.begin, m.end - m.begin);
        if (pick(0, 1) == 1) {
            const std::size_t colon = member.find(':');
            if (colon != std::string::npos) {
                member = member.substr(0, colon + 1) + " 0";
            }
        }
        return s.substr(0, m.end) + ", " + member + s.substr(m.end);
    }

    /// A value replaced by one of another type.
    std::string wrong_type(std::string s) {
        static constexpr std::string_view values[] = {"null",
                                                      "true",
                                                      "false",
                                                      "\"text\"",
                                                      "\"\"",
                                                      "[]",
                                                      "{}",
                                                      "[1, 2, 3]",
                                                      "{\"x\": 1}",
                                                      "-1",
                                                      "0",
                                                      "\"wall\"",
                                                      "[\"wall\", \"wall\"]",
                                                      "\"\\u0000\"",
                                                      "\"\\ud800\""};
        const Layout l = layout(s);
        if (l.values.empty()) {
            return flip_bytes(std::move(s));
        }
        return replace(s, l.values[pick(0, l.values.size() - 1)],
                       values[pick(0, std::size(values) - 1)]);
    }

    /// A value (or an object member) removed, leaving the commas as they were.
    std::string drop_value(std::string s) {
        const Layout l = layout(s);
        const auto& spans = (pick(0, 1) == 1 && !l.members.empty()) ? l.members : l.values;
        if (spans.empty()) {
            return truncate(std::move(s));
        }
        return replace(s, spans[pick(0, spans.size() - 1)], "");
    }

    /// A value copied over another one.
    std::string splice_value(std::string s) {
        const Layout l = layout(s);
        if (l.values.size() < 2) {
            return flip_bytes(std::move(s));
        }
        const Span from = l.values[pick(0, l.values.size() - 1)];
        const Span to = l.values[pick(0, l.values.size() - 1)];
        return replace(s, to, s.substr(from.begin, from.end - from.begin));
    }

    /// A structural character (bracket, quote, comma, colon, backslash) inserted somewhere.
    std::string insert_structural(std::string s) {
        static constexpr std::string_view chars = "[]{}\",:\\";
        const std::size_t at = s.empty() ? 0 : pick(0, s.size());
        s.insert(at, 1, chars[pick(0, chars.size() - 1)]);
        return s;
    }

    /// Value, number and member spans of a JSON text, found without recursion. Tolerant: on text
    /// that is not JSON it returns whatever spans it could make out.
    static Layout layout(std::string_view s) {
        Layout out;
        std::vector<std::size_t> open;   // starts of the open containers
        std::vector<std::size_t> key_at; // member start per open container (npos: none)
        std::size_t pending_key = std::string::npos;
        const auto value_done = [&](std::size_t b, std::size_t e) {
            out.values.push_back({b, e});
            if (pending_key != std::string::npos) {
                out.members.push_back({pending_key, e});
                pending_key = std::string::npos;
            }
        };
        std::size_t i = 0;
        while (i < s.size()) {
            const char c = s[i];
            if (c == '"') {
                std::size_t j = i + 1;
                while (j < s.size() && s[j] != '"') {
                    j += s[j] == '\\' ? 2 : 1;
                }
                j = std::min(j + 1, s.size());
                std::size_t k = j;
                while (k < s.size() &&
                       (s[k] == ' ' || s[k] == '\n' || s[k] == '\t' || s[k] == '\r')) {
                    ++k;
                }
                if (k < s.size() && s[k] == ':') {
                    pending_key = i;
                    i = k + 1;
                } else {
                    value_done(i, j);
                    i = j;
                }
            } else if (c == '[' || c == '{') {
                open.push_back(i);
                key_at.push_back(pending_key);
                pending_key = std::string::npos;
                ++i;
            } else if (c == ']' || c == '}') {
                if (!open.empty()) {
                    const std::size_t b = open.back();
                    open.pop_back();
                    pending_key = key_at.back();
                    key_at.pop_back();
                    value_done(b, i + 1);
                }
                ++i;
            } else if (c == '-' || (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z')) {
                std::size_t j = i;
                while (j < s.size() &&
                       (s[j] == '-' || s[j] == '+' || s[j] == '.' || (s[j] >= '0' && s[j] <= '9') ||
                        (s[j] >= 'a' && s[j] <= 'z') || s[j] == 'E')) {
                    ++j;
                }
                if (c == '-' || (c >= '0' && c <= '9')) {
                    out.numbers.push_back({i, j});
                }
                value_done(i, j);
                i = j;
            } else {
                ++i;
            }
        }
        return out;
    }

private:
    static std::string replace(const std::string& s, Span span, std::string_view with) {
        return s.substr(0, span.begin) + std::string(with) + s.substr(span.end);
    }

    std::mt19937_64 m_rng;
};

} // namespace drumbeat::test
