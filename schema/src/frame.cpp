#include "drumbeat/schema/frame.hpp"

#include "drumbeat/schema/error.hpp"

#include <fmt/format.h>

namespace drumbeat::schema {

void Frame::validate(std::size_t n) const {
    if (position.size() != 3 * n || velocity.size() != 3 * n) {
        throw SchemaMismatch(fmt::format(
            "frame at t = {} s holds {} position and {} velocity values; {} particles need {} each",
            time, position.size(), velocity.size(), n, 3 * n));
    }
}

} // namespace drumbeat::schema
