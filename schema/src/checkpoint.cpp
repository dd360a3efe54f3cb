#include "drumbeat/schema/checkpoint.hpp"

#include "drumbeat/schema/error.hpp"

#include <fmt/format.h>

namespace drumbeat::schema {

std::size_t checkpoint_type_size(CheckpointType type) noexcept {
    switch (type) {
    case CheckpointType::f64:
    case CheckpointType::u64:
    case CheckpointType::i64:
        return 8;
    case CheckpointType::u32:
    case CheckpointType::i32:
        return 4;
    case CheckpointType::u8:
        return 1;
    }
    return 1;
}

const CheckpointArray& Checkpoint::array(const std::string& name, CheckpointType type,
                                         std::uint64_t cols) const {
    for (const auto& a : arrays) {
        if (a.name == name) {
            if (a.type != type || a.cols != cols) {
                throw SchemaMismatch(fmt::format("checkpoint array {}: {} columns of type {} where "
                                                 "{} of type {} are expected",
                                                 name, a.cols, static_cast<int>(a.type), cols,
                                                 static_cast<int>(type)));
            }
            return a;
        }
    }
    throw SchemaMismatch(fmt::format("checkpoint array {} is missing", name));
}

bool Checkpoint::has(const std::string& name) const noexcept {
    for (const auto& a : arrays) {
        if (a.name == name) {
            return true;
        }
    }
    return false;
}

void Checkpoint::throw_not_scalar(const std::string& name, std::size_t size) {
    throw SchemaMismatch(
        fmt::format("checkpoint array {} holds {} values where 1 is expected", name, size));
}

} // namespace drumbeat::schema
