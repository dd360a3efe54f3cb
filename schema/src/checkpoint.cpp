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

void Checkpoint::drain() {
    if (!writer) {
        return;
    }
    for (CheckpointArray& a : arrays) {
        drained_bytes += a.rows() * a.row_bytes();
        ++drained_arrays;
        writer(std::move(a));
    }
    std::vector<CheckpointArray>().swap(arrays);
}

std::vector<std::uint8_t> CheckpointArray::dense() const {
    if (!sparse) {
        return bytes;
    }
    const std::uint64_t row = row_bytes();
    if (held.size() * row != bytes.size()) {
        throw InternalError(fmt::format("checkpoint array {}: {} bytes for {} held rows of {}",
                                        name, bytes.size(), held.size(), row));
    }
    std::vector<std::uint8_t> out(total_rows * row, 0);
    for (std::size_t k = 0; k < held.size(); ++k) {
        if (held[k] >= total_rows) {
            throw InternalError(
                fmt::format("checkpoint array {}: held row {} of {}", name, held[k], total_rows));
        }
        std::memcpy(out.data() + held[k] * row, bytes.data() + k * row, row);
    }
    return out;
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
    return deferred_array(name) != nullptr;
}

const DeferredArray* Checkpoint::deferred_array(const std::string& name) const noexcept {
    for (const auto& d : deferred) {
        if (d.name == name) {
            return &d;
        }
    }
    return nullptr;
}

void Checkpoint::throw_not_scalar(const std::string& name, std::size_t size) {
    throw SchemaMismatch(
        fmt::format("checkpoint array {} holds {} values where 1 is expected", name, size));
}

} // namespace drumbeat::schema
