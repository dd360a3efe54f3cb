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

} // namespace

std::string h5_error_detail() {
    std::string detail;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &detail);
    H5Eclear2(H5E_DEFAULT);
    return detail;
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
