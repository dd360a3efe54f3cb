#pragma once
/// @file service_error.hpp
/// An error the query service turns into an error reply (docs/SERVICE_PROTOCOL.md §4):
///   {"ok": false, "error": {"code": "<code>", "message": "<what, where, what is allowed>"}}
#include "drumbeat/schema/error.hpp"

#include <string>

namespace drumbeat::analyzer {

enum class ServiceErrorCode : std::uint8_t {
    bad_request, ///< not JSON, not an object, a missing or mistyped field, a bad value
    unknown_op,  ///< "op" names no operation
    bad_path,    ///< a run name that is absolute, has "..", or resolves outside the data dir
    not_found,   ///< no such run file inside the data dir
    bad_run,     ///< the file is not a readable run (not HDF5, another schema version)
    too_large,   ///< over a documented limit (request bytes, grid cells, windows, frames)
    forbidden,   ///< an op this service was not started to allow (shutdown)
    internal,    ///< a bug: the service keeps serving
};

[[nodiscard]] inline const char* to_string(ServiceErrorCode code) noexcept {
    switch (code) {
    case ServiceErrorCode::bad_request:
        return "bad_request";
    case ServiceErrorCode::unknown_op:
        return "unknown_op";
    case ServiceErrorCode::bad_path:
        return "bad_path";
    case ServiceErrorCode::not_found:
        return "not_found";
    case ServiceErrorCode::bad_run:
        return "bad_run";
    case ServiceErrorCode::too_large:
        return "too_large";
    case ServiceErrorCode::forbidden:
        return "forbidden";
    case ServiceErrorCode::internal:
        return "internal";
    }
    return "internal";
}

class ServiceError : public Error {
public:
    ServiceError(ServiceErrorCode code, const std::string& message)
        : Error(message), m_code(code) {}
    [[nodiscard]] ServiceErrorCode code() const noexcept { return m_code; }

private:
    ServiceErrorCode m_code;
};

} // namespace drumbeat::analyzer
