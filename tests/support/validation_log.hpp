#pragma once
/// @file validation_log.hpp
/// The machine-readable result of one `[validation]` check: the check, its reference and
/// tolerance as text, the measured value as a number, its unit and the Catch2 test it comes
/// from, as one JSON object. Each call prints
///
///     VALIDATION {"check": "...", "reference": "...", "tolerance": "...", "measured": 0.9132,
///                 "unit": "", "test": "..."}
///
/// on one line of standard output, and appends the object alone as one line to the file named
/// by the environment variable DRUMBEAT_VALIDATION_LOG when it is set (one write per line, so
/// several test processes may share the file). tools/validation-table turns these lines into
/// the table of docs/VALIDATION.md. Reporting is independent of the test's CHECKs: call it
/// before them, so a failing check still leaves its measured value in the log.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <string_view>

namespace drumbeat::test {

/// `text` as a JSON string literal (quotes, backslashes and control characters escaped; UTF-8
/// passes through).
inline std::string json_quoted(std::string_view text) {
    std::string out = "\"";
    for (const char c : text) {
        switch (c) {
        case '"':
            out += "\\\"";
            break;
        case '\\':
            out += "\\\\";
            break;
        case '\n':
            out += "\\n";
            break;
        case '\t':
            out += "\\t";
            break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
                out += buf;
            } else {
                out += c;
            }
        }
    }
    return out + "\"";
}

/// A number as JSON: 6 significant digits, null when not finite.
inline std::string json_number(double value) {
    if (!std::isfinite(value)) {
        return "null";
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", value);
    return buf;
}

struct ValidationCheck {
    std::string check;     ///< what is compared, e.g. "restitution 6–6 mm, input 0.91"
    std::string reference; ///< the expected value and where it comes from
    std::string tolerance; ///< as the test applies it, e.g. "1 % relative"
    double measured = 0;   ///< what the test measured
    std::string unit;      ///< unit of `measured` ("" for a ratio)
};

/// Reports one check (see the file comment); returns the JSON object written.
inline std::string report_validation(const ValidationCheck& c) {
    const std::string json =
        "{\"check\": " + json_quoted(c.check) + ", \"reference\": " + json_quoted(c.reference) +
        ", \"tolerance\": " + json_quoted(c.tolerance) +
        ", \"measured\": " + json_number(c.measured) + ", \"unit\": " + json_quoted(c.unit) +
        ", \"test\": " + json_quoted(Catch::getResultCapture().getCurrentTestName()) + "}";
    std::cout << "VALIDATION " << json << std::endl;
    if (const char* path = std::getenv("DRUMBEAT_VALIDATION_LOG"); path != nullptr && *path) {
        if (std::FILE* f = std::fopen(path, "a")) {
            const std::string line = json + "\n";
            (void)std::fwrite(line.data(), 1, line.size(), f);
            (void)std::fclose(f);
        }
    }
    return json;
}

} // namespace drumbeat::test
