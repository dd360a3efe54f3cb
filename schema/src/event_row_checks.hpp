#pragma once
/// @file event_row_checks.hpp
/// What RunFileReader checks in every row it delivers (docs/ANALYZER_CLI.md "Corrupt and
/// incomplete runs"): event times finite and non-decreasing, also across consecutive reads; pair
/// indices inside /meta/pairs; energies finite and above the run's round-off floor
/// (energy_floor.hpp), speeds finite and >= 0; kinds EventKind values; and,
/// at open, the numbers of /meta and /particles. Each check is a branch-free pass over the block
/// (a compare per value); only when it fails does a scan find the first bad row, and the
/// SchemaMismatch names the file, the dataset and that row.
#include "drumbeat/schema/energy_floor.hpp"
#include "drumbeat/schema/run_meta.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

namespace drumbeat::schema {

class EventRowChecks {
public:
    EventRowChecks() = default;
    /// `path` names the file in messages; `pair_count` is the number of /meta/pairs entries.
    /// `floors` (J, <= 0): the most negative energies accepted (energy_floors of the run).
    EventRowChecks(std::string path, std::size_t pair_count, EnergyFloors floors)
        : m_path(std::move(path)), m_pair_count(pair_count), m_floors(floors) {}

    /// Times of rows [row0, row0 + n): finite and non-decreasing, and not before the last
    /// time checked when the previous call ended at row0.
    void check_times(const double* t, std::size_t n, std::uint64_t row0);
    /// Pair indices of rows [row0, row0 + n) below pair_count.
    void check_pairs(const std::uint8_t* p, std::size_t n, std::uint64_t row0) const;
    /// Impact speeds (/events/`name`, m/s: `unit`) finite and >= kSpeedFloor. The engine writes
    /// speeds >= 0; runs of engines before it clamped a grazing first touch hold tiny negative
    /// approach speeds (-2.4e-5 m/s seen in a 30-s paper run), which stay readable.
    static constexpr float kSpeedFloor = -1e-3f;
    void check_non_negative(const float* v, std::size_t n, std::uint64_t row0, const char* name,
                            const char* unit) const {
        check_at_least(v, n, row0, name, unit, kSpeedFloor);
    }
    /// Totals (/events/energy, J) finite and >= the floor of totals.
    void check_totals(const float* v, std::size_t n, std::uint64_t row0, const char* name) const {
        check_at_least(v, n, row0, name, "J", static_cast<float>(m_floors.total));
    }
    /// Parts (/events/energy_normal, ..., J) finite and >= the floor of parts.
    void check_parts(const float* v, std::size_t n, std::uint64_t row0, const char* name) const {
        check_at_least(v, n, row0, name, "J", static_cast<float>(m_floors.part));
    }
    /// Kinds of rows [row0, row0 + n) at most kMaxEventKind.
    void check_kinds(const std::uint8_t* v, std::size_t n, std::uint64_t row0) const;

    /// The numbers of /meta a reader computes with are finite (a NaN drum diameter would size
    /// grids and columns from NaN), particle radii finite and >= 0, species indices in range.
    static void check_meta(const RunMeta& meta, const std::string& path);

private:
    void check_at_least(const float* v, std::size_t n, std::uint64_t row0, const char* name,
                        const char* unit, float floor) const;
    [[nodiscard]] std::string dataset(const char* name) const;
    [[noreturn]] void time_error(double t, double previous, std::uint64_t row,
                                 bool has_previous) const;

    std::string m_path;
    std::size_t m_pair_count = 0;
    EnergyFloors m_floors;
    std::uint64_t m_checked_end = 0; ///< the row after the last time checked
    double m_checked_last = 0.0;     ///< its time
};

} // namespace drumbeat::schema
