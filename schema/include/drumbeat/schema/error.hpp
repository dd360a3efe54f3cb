#pragma once
/// @file error.hpp
/// The project's error hierarchy. Every message says what failed, where, and what is allowed.
///
///   Error            — base of everything drumbeat throws on purpose
///   ├─ ConfigError   — bad scene or option; carries the JSON pointer of the bad key (exit code 2)
///   ├─ IoError       — a file or socket could not be read or written (exit code 2 for inputs)
///   ├─ SchemaMismatch— a file or message of another schema version, or malformed contents
///   └─ InternalError — a broken invariant: a bug, please report it (exit code 1)
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace drumbeat {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Bad user input in a scene file or an option. `pointer()` is the RFC 6901 JSON pointer of the
/// offending key ("/drum/diameter"), empty when the whole document is at fault.
class ConfigError : public Error {
public:
    ConfigError(std::string pointer, const std::string& message)
        : Error(pointer.empty() ? message : pointer + ": " + message),
          m_pointer(std::move(pointer)) {}
    [[nodiscard]] const std::string& pointer() const noexcept { return m_pointer; }

private:
    std::string m_pointer;
};

class IoError : public Error {
public:
    using Error::Error;
};

class SchemaMismatch : public Error {
public:
    using Error::Error;
};

class InternalError : public Error {
public:
    explicit InternalError(const std::string& what)
        : Error("internal error (a bug — please report it): " + what) {}
};

/// A message as one line (the programs' "error:" lines, the Python module's exceptions):
/// newlines inside it (HDF5's error stack, nested errors) become spaces, trailing spaces go.
[[nodiscard]] inline std::string one_line(std::string message) {
    for (auto& c : message) {
        if (c == '\n' || c == '\r') {
            c = ' ';
        }
    }
    while (!message.empty() && message.back() == ' ') {
        message.pop_back();
    }
    return message;
}

/// `text` quoted in a message: its first `limit` bytes, control characters written \u00XX (a
/// NUL would end the message there, a newline split it).
[[nodiscard]] inline std::string printable(std::string_view text, std::size_t limit = 200) {
    constexpr char kHex[] = "0123456789abcdef";
    std::string out;
    for (const char c : text.substr(0, limit)) {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20 || u == 0x7f) {
            out += "\\u00";
            out += kHex[u >> 4];
            out += kHex[u & 0xf];
        } else {
            out += c;
        }
    }
    if (text.size() > limit) {
        out += "...";
    }
    return out;
}

} // namespace drumbeat
