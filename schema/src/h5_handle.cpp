#include "h5_handle.hpp"

#include "drumbeat/schema/error.hpp"

#include <fmt/format.h>

namespace drumbeat::schema {

void h5_quiet_errors() {
    thread_local bool quiet = false;
    if (!quiet) {
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
        quiet = true;
    }
}

namespace {

herr_t innermost(unsigned n, const H5E_error2_t* err, void* data) {
    if (n == 0 && err->desc != nullptr) {
        *static_cast<std::string*>(data) = err->desc;
    }
    return 0;
}

/// `text` on one line: control characters (HDF5's I/O errors embed ctime(), which ends in a
/// newline: "time = Fri Dec 18 13:41:01 2026\n, filename = ...") become spaces, runs of spaces
/// one space, none before a comma or at either end.
std::string one_line(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        const char d = static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? ' ' : c;
        if (d == ' ' && (out.empty() || out.back() == ' ')) {
            continue;
        }
        if (d == ',' && !out.empty() && out.back() == ' ') {
            out.back() = ',';
            continue;
        }
        out.push_back(d);
    }
    while (!out.empty() && out.back() == ' ') {
        out.pop_back();
    }
    return out;
}

} // namespace

std::string h5_error_detail() {
    std::string detail;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &detail);
    H5Eclear2(H5E_DEFAULT);
    return one_line(detail);
}

void h5_fail(const std::string& operation, const std::string& where) {
    const std::string detail = h5_error_detail();
    throw IoError(fmt::format("HDF5 {} failed ({}){}{}", operation, where,
                              detail.empty() ? "" : ": ", detail));
}

H5Handle::H5Handle(hid_t id, Closer closer, const char* operation, const std::string& where)
    : m_id(id), m_closer(closer) {
    if (id < 0) {
        h5_fail(operation, where);
    }
}

void H5Handle::close(const std::string& where) {
    if (m_id >= 0) {
        const hid_t id = std::exchange(m_id, H5I_INVALID_HID);
        h5_check(m_closer(id), "close", where);
    }
}

void H5Handle::reset() noexcept {
    if (m_id >= 0) {
        m_closer(m_id);
        m_id = H5I_INVALID_HID;
    }
}

} // namespace drumbeat::schema
