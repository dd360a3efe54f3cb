#pragma once
/// @file h5_handle.hpp
/// Thin RAII over the HDF5 C API (1.10): an owned identifier (file, group, dataset, dataspace,
/// datatype, property list, attribute) closed by its own H5?close, plus the checked-call helpers
/// every HDF5 call of drumbeat goes through.
///
/// Errors: every call is checked; a failure throws IoError naming the operation and the place
/// ("file F, dataset D") and adding the innermost message of HDF5's error stack. HDF5's own
/// automatic error printing is switched off (H5Eset_auto2) in every thread that uses these
/// helpers, so errors reach the user only through our messages.
///
/// This header includes <hdf5.h>: only targets that link HDF5 (schema internals and its tests)
/// may include it. Public interfaces use RunFileWriter / RunFileReader instead.
#include <hdf5.h>
#include <string>
#include <utility>

namespace drumbeat::schema {

/// Switches off HDF5's automatic error printing for the calling thread (HDF5 is built
/// thread-safe on Debian, so the setting is per thread). Cheap after the first call.
void h5_quiet_errors();

/// The innermost description on the calling thread's HDF5 error stack ("" if none), on one line
/// (control characters and the newline of an embedded ctime() removed); clears the stack.
std::string h5_error_detail();

/// Throws IoError("HDF5 <operation> failed (<where>): <detail>").
[[noreturn]] void h5_fail(const std::string& operation, const std::string& where);

/// Checks an herr_t / htri_t style status (< 0 is failure) and returns it.
inline int h5_check(int status, const char* operation, const std::string& where) {
    if (status < 0) {
        h5_fail(operation, where);
    }
    return status;
}

/// An owned HDF5 identifier. Move-only; closes with the function given at construction.
class H5Handle {
public:
    using Closer = herr_t (*)(hid_t);

    H5Handle() noexcept = default;
    /// Takes ownership of `id`; throws IoError naming `operation` and `where` if id < 0.
    H5Handle(hid_t id, Closer closer, const char* operation, const std::string& where);
    ~H5Handle() { reset(); }

    H5Handle(const H5Handle&) = delete;
    H5Handle& operator=(const H5Handle&) = delete;
    H5Handle(H5Handle&& other) noexcept
        : m_id(std::exchange(other.m_id, H5I_INVALID_HID)), m_closer(other.m_closer) {}
    H5Handle& operator=(H5Handle&& other) noexcept {
        if (this != &other) {
            reset();
            m_id = std::exchange(other.m_id, H5I_INVALID_HID);
            m_closer = other.m_closer;
        }
        return *this;
    }

    [[nodiscard]] hid_t get() const noexcept { return m_id; }
    [[nodiscard]] bool valid() const noexcept { return m_id >= 0; }
    /// Closes now, reporting a failure (unlike the destructor, which cannot throw).
    void close(const std::string& where);
    void reset() noexcept;

    // Named constructors for the common kinds, each checked.
    static H5Handle file(hid_t id, const std::string& where) {
        return {id, H5Fclose, "file open/create", where};
    }
    static H5Handle group(hid_t id, const std::string& where) {
        return {id, H5Gclose, "group open/create", where};
    }
    static H5Handle dataset(hid_t id, const std::string& where) {
        return {id, H5Dclose, "dataset open/create", where};
    }
    static H5Handle space(hid_t id, const std::string& where) {
        return {id, H5Sclose, "dataspace", where};
    }
    static H5Handle type(hid_t id, const std::string& where) {
        return {id, H5Tclose, "datatype", where};
    }
    static H5Handle plist(hid_t id, const std::string& where) {
        return {id, H5Pclose, "property list", where};
    }
    static H5Handle attribute(hid_t id, const std::string& where) {
        return {id, H5Aclose, "attribute open/create", where};
    }

private:
    hid_t m_id = H5I_INVALID_HID;
    Closer m_closer = nullptr;
};

} // namespace drumbeat::schema
