#include "event_row_checks.hpp"

#include "drumbeat/schema/collision_event.hpp"
#include "drumbeat/schema/error.hpp"
#include "h5_layout.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace drumbeat::schema {

namespace L = h5_layout;

namespace {

/// Whether t[0..n) is non-decreasing, starting from `previous`, and below +inf (NaN fails: every
/// test is !(a >= b) or !(a < inf)). GCC 12 does not vectorise the compare of doubles, so SSE2
/// (the x86-64 baseline) does it by hand: two compares per two rows, no branch.
bool times_in_order(const double* t, std::size_t n, double previous) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    if (n == 0) {
        return true;
    }
    bool bad = !(t[0] >= previous) || !(t[0] < kInf);
    std::size_t k = 1;
#if defined(__SSE2__)
    const __m128d inf = _mm_set1_pd(kInf);
    __m128d flags = _mm_setzero_pd();
    for (; k + 2 <= n; k += 2) {
        const __m128d now = _mm_loadu_pd(t + k);
        const __m128d before = _mm_loadu_pd(t + k - 1);
        flags = _mm_or_pd(flags, _mm_or_pd(_mm_cmpnge_pd(now, before), _mm_cmpnlt_pd(now, inf)));
    }
    bad = bad || _mm_movemask_pd(flags) != 0;
#endif
    for (; k < n; ++k) {
        bad = bad || !(t[k] >= t[k - 1]) || !(t[k] < kInf);
    }
    return !bad;
}

} // namespace

std::string EventRowChecks::dataset(const char* name) const {
    return fmt::format("file {}: {}/{}", m_path, L::kEvents, name);
}

void EventRowChecks::check_times(const double* t, std::size_t n, std::uint64_t row0) {
    if (n == 0) {
        return;
    }
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const bool follows = row0 > 0 && row0 == m_checked_end;
    const double first_previous = follows ? m_checked_last : -kInf;
    // A branch-free pass first; the slow scan below runs only on failure.
    if (!times_in_order(t, n, first_previous)) {
        double previous = first_previous;
        for (std::size_t k = 0; k < n; ++k) {
            if (!(t[k] >= previous && t[k] < kInf)) {
                time_error(t[k], previous, row0 + k, k > 0 || follows);
            }
            previous = t[k];
        }
    }
    m_checked_end = row0 + n;
    m_checked_last = t[n - 1];
}

void EventRowChecks::time_error(double t, double previous, std::uint64_t row,
                                bool has_previous) const {
    const std::string where = dataset(L::kTime);
    if (!std::isfinite(t)) {
        throw SchemaMismatch(fmt::format("{} row {}: time {} s; allowed: finite times (the "
                                         "file is corrupt)",
                                         where, row, t));
    }
    throw SchemaMismatch(fmt::format("{} row {}: time {} s is before row {} ({} s); allowed: "
                                     "non-decreasing times (the file is corrupt)",
                                     where, row, t, has_previous ? row - 1 : row, previous));
}

void EventRowChecks::check_pairs(const std::uint8_t* p, std::size_t n, std::uint64_t row0) const {
    std::uint8_t largest = 0; // a vectorised max; the scan below runs only on failure
    for (std::size_t k = 0; k < n; ++k) {
        largest = std::max(largest, p[k]);
    }
    if (n == 0 || largest < m_pair_count) {
        return;
    }
    for (std::size_t k = 0; k < n; ++k) {
        if (p[k] >= m_pair_count) {
            throw SchemaMismatch(fmt::format(
                "{} row {}: pair index {}; allowed: 0..{} (/meta/pairs has {} entries; the "
                "file is corrupt)",
                dataset(L::kPair), row0 + k, p[k], static_cast<long long>(m_pair_count) - 1,
                m_pair_count));
        }
    }
}

void EventRowChecks::check_at_least(const float* v, std::size_t n, std::uint64_t row0,
                                    const char* name, const char* unit, float floor) const {
    constexpr float kMax = std::numeric_limits<float>::max();
    int bad = 0; // a vectorised pass; the scan below runs only on failure
    for (std::size_t k = 0; k < n; ++k) {
        // Fails for NaN, values below the floor and +inf.
        bad |= static_cast<int>(!(v[k] >= floor)) | static_cast<int>(!(v[k] <= kMax));
    }
    if (bad == 0) {
        return;
    }
    for (std::size_t k = 0; k < n; ++k) {
        if (!(v[k] >= floor && v[k] <= kMax)) {
            throw SchemaMismatch(fmt::format(
                "{} row {}: {} {}; allowed: a finite number >= {}{} (the file is corrupt)",
                dataset(name), row0 + k, v[k], unit, floor,
                floor == kSpeedFloor ? " (event_row_checks.hpp)"
                : floor < 0.0f       ? " (energy_floor.hpp: this run's floor)"
                                     : ""));
        }
    }
}

void EventRowChecks::check_kinds(const std::uint8_t* v, std::size_t n, std::uint64_t row0) const {
    std::uint8_t largest = 0;
    for (std::size_t k = 0; k < n; ++k) {
        largest = std::max(largest, v[k]);
    }
    if (largest <= kMaxEventKind) {
        return;
    }
    for (std::size_t k = 0; k < n; ++k) {
        if (v[k] > kMaxEventKind) {
            throw SchemaMismatch(fmt::format("{} row {}: kind {}; allowed: 0..{} (the file "
                                             "is corrupt)",
                                             dataset(L::kKind), row0 + k, v[k], kMaxEventKind));
        }
    }
}

void EventRowChecks::check_meta(const RunMeta& meta, const std::string& path) {
    const auto finite = [&](double v, const char* name, bool non_negative) {
        if (!std::isfinite(v) || (non_negative && v < 0.0)) {
            throw SchemaMismatch(fmt::format("file {}: /meta {} is {}; allowed: a finite "
                                             "number{} (the file is corrupt)",
                                             path, name, v, non_negative ? " >= 0" : ""));
        }
    };
    finite(meta.drum_diameter, L::kDrumDiameter, true);
    finite(meta.drum_length, L::kDrumLength, true);
    finite(meta.drum_speed, L::kDrumSpeed, false);
    finite(meta.frame_interval, L::kFrameInterval, true);
    finite(meta.segment_interval, L::kSegmentInterval, true);
    for (const auto& sp : meta.species) {
        finite(sp.diameter, "species/diameter", true);
        finite(sp.density, "species/density", true);
    }
    for (std::size_t p = 0; p < meta.particles.size(); ++p) {
        if (!(meta.particles.radius[p] >= 0.0f &&
              meta.particles.radius[p] <= std::numeric_limits<float>::max()) ||
            meta.particles.species[p] >= meta.species.size()) {
            throw SchemaMismatch(fmt::format(
                "file {}: /particles row {}: radius {} m, species {}; allowed: a finite "
                "radius >= 0 and a species index below {} (the file is corrupt)",
                path, p, meta.particles.radius[p], meta.particles.species[p], meta.species.size()));
        }
    }
}

} // namespace drumbeat::schema
