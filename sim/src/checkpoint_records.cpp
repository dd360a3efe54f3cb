#include "checkpoint_records.hpp"

#include "checkpoint_rows.hpp"
#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <cstring>
#include <fmt/format.h>

namespace drumbeat::sim {

namespace {

// A contact record as f8 values, field by field: the history (ξ, n̂, F_n elastic and damping,
// F_t, the rolling torques, U_n, U_t, active), a wall's drum torque, then the episode
// (segment start, its three energies, Σ|ΔE| x, Σ|ΔE|, impact speed, impact pending).
constexpr std::size_t kHistoryValues = 20;
constexpr std::size_t kEpisodeValues = 10;
constexpr std::size_t kPairValues = kHistoryValues + kEpisodeValues;
constexpr std::size_t kWallValues = kHistoryValues + 3 + kEpisodeValues;

// Written into and read from the checkpoint array's bytes in place (native f8): a copy of the
// records as doubles would cost as much again (about 0.8 kB a particle for the walls).
struct Values {
    std::uint8_t* at;
    void vec(const Vec3& v) {
        num(v[0]);
        num(v[1]);
        num(v[2]);
    }
    void num(double x) {
        std::memcpy(at, &x, sizeof x);
        at += sizeof x;
    }
};

struct Reader {
    const std::uint8_t* at;
    Vec3 vec() {
        const double x = num();
        const double y = num();
        return {x, y, num()};
    }
    double num() {
        double x = 0;
        std::memcpy(&x, at, sizeof x);
        at += sizeof x;
        return x;
    }
};

/// A new f8 array `name` of `rows` rows of `cols` values, unfilled (its bytes).
std::uint8_t* add_array(schema::Checkpoint& cp, const std::string& name, std::size_t rows,
                        std::size_t cols) {
    cp.arrays.push_back({name, schema::CheckpointType::f64, cols, {}, false, {}, 0});
    auto& bytes = cp.arrays.back().bytes;
    bytes.resize(rows * cols * sizeof(double));
    return bytes.data();
}

void put_history(Values& o, const ContactHistory& h) {
    o.vec(h.tangential);
    o.vec(h.normal);
    o.num(h.fn_elastic);
    o.num(h.fn_damping);
    o.vec(h.ft);
    o.vec(h.roll_1);
    o.vec(h.roll_2);
    o.num(h.energy_normal);
    o.num(h.energy_tangential);
    o.num(h.active ? 1.0 : 0.0);
}

void get_history(Reader& r, ContactHistory& h) {
    h.tangential = r.vec();
    h.normal = r.vec();
    h.fn_elastic = r.num();
    h.fn_damping = r.num();
    h.ft = r.vec();
    h.roll_1 = r.vec();
    h.roll_2 = r.vec();
    h.energy_normal = r.num();
    h.energy_tangential = r.num();
    h.active = r.num() != 0.0;
}

void put_episode(Values& o, const ContactEpisode& e) {
    o.num(e.segment_start);
    o.num(e.energy_normal);
    o.num(e.energy_tangential);
    o.num(e.energy_rolling);
    o.vec(e.weighted_point);
    o.num(e.weight);
    o.num(static_cast<double>(e.impact_speed)); // a float, exact in a double
    o.num(e.impact_pending ? 1.0 : 0.0);
}

void get_episode(Reader& r, ContactEpisode& e) {
    e.segment_start = r.num();
    e.energy_normal = r.num();
    e.energy_tangential = r.num();
    e.energy_rolling = r.num();
    e.weighted_point = r.vec();
    e.weight = r.num();
    e.impact_speed = static_cast<float>(r.num());
    e.impact_pending = r.num() != 0.0;
}

} // namespace

void put_pair_records(schema::Checkpoint& cp, const std::string& name,
                      const std::vector<TrackedContact>& records) {
    Values o{add_array(cp, name, records.size(), kPairValues)};
    for (const auto& c : records) {
        put_history(o, c.history);
        put_episode(o, c.episode);
    }
}

std::vector<TrackedContact> get_pair_records(const schema::Checkpoint& cp,
                                             const std::string& name) {
    schema::CheckpointArray read; // (a deferred array, read from the file)
    const bool deferred = cp.deferred_array(name) != nullptr;
    if (deferred) {
        read = read_deferred(cp, name, schema::CheckpointType::f64, kPairValues,
                             pair_record_rows(cp, name), {});
    }
    const auto& a = deferred ? read : cp.array(name, schema::CheckpointType::f64, kPairValues);
    std::vector<TrackedContact> out(a.rows());
    Reader r{a.bytes.data()};
    for (auto& c : out) {
        get_history(r, c.history);
        get_episode(r, c.episode);
    }
    return out;
}

std::vector<TrackedContact> get_pair_records(const schema::Checkpoint& cp, const std::string& name,
                                             std::span<const std::uint32_t> rows) {
    const std::uint64_t total = pair_record_rows(cp, name);
    for (const std::uint32_t row : rows) {
        if (row >= total) {
            throw SchemaMismatch(
                fmt::format("checkpoint array {}: record {} of {}", name, row, total));
        }
    }
    constexpr std::size_t kBytes = kPairValues * sizeof(double);
    std::vector<TrackedContact> out(rows.size());
    const auto decode = [](const std::uint8_t* at, TrackedContact& c) {
        Reader r{at};
        get_history(r, c.history);
        get_episode(r, c.episode);
    };
    if (cp.deferred_array(name) == nullptr) {
        const auto& a = cp.array(name, schema::CheckpointType::f64, kPairValues);
        for (std::size_t k = 0; k < rows.size(); ++k) {
            decode(a.bytes.data() + std::size_t{rows[k]} * kBytes, out[k]);
        }
        return out;
    }
    // From the file, the rows wanted alone (read in ascending order, each once).
    std::vector<std::uint32_t> sorted(rows.begin(), rows.end());
    std::sort(sorted.begin(), sorted.end());
    sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
    const auto a = read_deferred(cp, name, schema::CheckpointType::f64, kPairValues, total, sorted);
    for (std::size_t k = 0; k < rows.size(); ++k) {
        const auto at = std::lower_bound(sorted.begin(), sorted.end(), rows[k]) - sorted.begin();
        decode(a.bytes.data() + static_cast<std::size_t>(at) * kBytes, out[k]);
    }
    return out;
}

// Sparse (schema::CheckpointArray): the rows of the particles with an open wall contact alone,
// the file's other rows zeros (their walls have no record).
void put_wall_records(schema::Checkpoint& cp, const std::string& name,
                      const WallContactStore& walls) {
    std::vector<std::uint64_t> held;
    for (std::size_t i = 0; i < walls.size(); ++i) {
        if (walls.active[i] != 0) {
            held.push_back(i);
        }
    }
    Values o{add_array(cp, name, held.size(), kWallCount * kWallValues)};
    schema::CheckpointArray& a = cp.arrays.back();
    a.sparse = true;
    a.total_rows = walls.size();
    const TrackedWallContact none{}; // a wall without an open contact: a zero record
    for (const std::uint64_t i : held) {
        for (std::size_t w = 0; w < kWallCount; ++w) {
            const TrackedWallContact* found = walls.find(i, w);
            const TrackedWallContact& c = found != nullptr ? *found : none;
            put_history(o, c.history);
            o.vec(c.history.torque_2);
            put_episode(o, c.episode);
        }
    }
    a.held = std::move(held);
}

std::size_t pair_record_rows(const schema::Checkpoint& cp, const std::string& name) {
    return array_rows(cp, name, schema::CheckpointType::f64, kPairValues);
}

std::size_t wall_record_rows(const schema::Checkpoint& cp, const std::string& name) {
    return cp.array(name, schema::CheckpointType::f64, kWallCount * kWallValues).rows();
}

void get_wall_records(const schema::Checkpoint& cp, const std::string& name,
                      std::span<const std::uint8_t> active, WallContactStore& out) {
    const auto& a = cp.array(name, schema::CheckpointType::f64, kWallCount * kWallValues);
    out.reset(active.size());
    constexpr std::size_t kRecordBytes = kWallValues * sizeof(double);
    const std::size_t rows = a.sparse ? a.held.size() : a.rows();
    for (std::size_t k = 0; k < rows; ++k) {
        const std::size_t i = a.sparse ? a.held[k] : k; // particle k's row, or the k-th held
        if (i >= active.size()) {
            break;
        }
        for (std::size_t w = 0; w < kWallCount; ++w) {
            if ((active[i] & (1U << w)) == 0) {
                continue; // (an older checkpoint's closed record: zero but for its signs)
            }
            Reader r{a.bytes.data() + (kWallCount * k + w) * kRecordBytes};
            TrackedWallContact c;
            get_history(r, c.history);
            c.history.torque_2 = r.vec();
            get_episode(r, c.episode);
            out.put(i, w, c);
        }
    }
}

} // namespace drumbeat::sim
