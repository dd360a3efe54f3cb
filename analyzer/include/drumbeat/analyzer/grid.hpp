#pragma once
/// @file grid.hpp
/// Regions of the drum for the analyzer (docs/DESIGN.md §6, docs/PHYSICS.md §5).
///
/// Cartesian grid: N × N × N' cells over the drum's bounding box [−D/2, D/2]² × [0, L];
/// index i along x (horizontal), j along y (vertical, up), k along z (the axis). Cell edge
/// h = D/N across, h_z = L/N' along the axis, N' = round(L·N/D) unless given.
///   i = floor((x + D/2)/h), j = floor((y + D/2)/h), k = floor(z/h_z)
/// Cylindrical grid (r, θ, z): i along r ∈ [0, D/2] (N rings of width D/(2N)), j along
/// θ = atan2(y, x) ∈ [0, 2π) (N_θ sectors, measured from +x towards +y), k along z as above.
///
/// Cells are half-open [lo, hi); a point exactly on the far outer boundary (x = D/2, r = D/2,
/// z = L) clamps into the last cell. A point farther than `tolerance` (m) outside the box (or,
/// cylindrical, outside the circle) is "outside": cell_of returns kOutside, never UB. NaN
/// coordinates are outside too. Points within the tolerance outside clamp into the edge cell.
///
/// Flat cell index: (i·n_j + j)·n_z + k — rows i, then j, then z.
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

namespace drumbeat::analyzer {

enum class GridKind : std::uint8_t { cartesian, cylindrical };

struct GridSpec {
    GridKind kind = GridKind::cartesian;
    int n = 20;               ///< cells per cross-section axis (cylindrical: rings along r)
    std::optional<int> axial; ///< N' cells along z; default round(L·N/D), at least 1
    int n_theta = 0;          ///< cylindrical only: sectors; 0 = 4·n
    double tolerance = 0.0;   ///< m; points this close outside the box clamp into it

    /// "20", "20x20x30" or "cyl:10x36x20" style label for messages and outputs.
    [[nodiscard]] std::string label() const;
};

class Grid {
public:
    static constexpr std::int32_t kOutside = -1;

    /// Throws ConfigError ("/grid") for n < 1, axial < 1, n_theta < 0, tolerance < 0, and for
    /// a drum with D <= 0 or L <= 0, or more than 2^31 − 3 cells.
    Grid(const GridSpec& spec, double diameter, double length);

    [[nodiscard]] const GridSpec& spec() const noexcept { return m_spec; }
    [[nodiscard]] GridKind kind() const noexcept { return m_spec.kind; }
    [[nodiscard]] int n_i() const noexcept { return m_ni; }
    [[nodiscard]] int n_j() const noexcept { return m_nj; }
    [[nodiscard]] int n_z() const noexcept { return m_nz; }
    [[nodiscard]] std::int32_t cell_count() const noexcept { return m_ni * m_nj * m_nz; }
    [[nodiscard]] double diameter() const noexcept { return m_diameter; }
    [[nodiscard]] double length() const noexcept { return m_length; }
    /// Cell edge across (Cartesian h = D/N; cylindrical ring width D/(2N)) and along z, m.
    [[nodiscard]] double cell_size() const noexcept { return m_h; }
    [[nodiscard]] double axial_cell_size() const noexcept { return m_hz; }

    [[nodiscard]] std::int32_t index(int i, int j, int k) const noexcept {
        return (i * m_nj + j) * m_nz + k;
    }
    [[nodiscard]] int i_of(std::int32_t cell) const noexcept { return cell / (m_nj * m_nz); }
    [[nodiscard]] int j_of(std::int32_t cell) const noexcept { return (cell / m_nz) % m_nj; }
    [[nodiscard]] int k_of(std::int32_t cell) const noexcept { return cell % m_nz; }

    /// Flat index of the cell holding (x, y, z), or kOutside.
    [[nodiscard]] std::int32_t cell_of(double x, double y, double z) const noexcept {
        const int k = bin(z * m_inv_hz, m_nz, m_tol_z);
        if (k < 0) {
            return kOutside;
        }
        if (m_spec.kind == GridKind::cartesian) {
            const int i = bin((x - m_x0) * m_inv_h, m_ni, m_tol_h);
            const int j = bin((y - m_x0) * m_inv_h, m_nj, m_tol_h);
            if ((i | j) < 0) {
                return kOutside;
            }
            return index(i, j, k);
        }
        return cylindrical_cell(x, y, k);
    }

    /// A warning when the cross-section cell size is outside 1.5–2 × the media diameter (the
    /// paper's guidance), nullopt when inside or when media_diameter <= 0.
    [[nodiscard]] std::optional<std::string> size_warning(double media_diameter) const;

private:
    /// floor(u) clamped into [0, n − 1] when −tol <= u <= n + tol, else −1 (NaN too).
    static int bin(double u, int n, double tol) noexcept {
        if (!(u >= -tol && u <= static_cast<double>(n) + tol)) {
            return -1;
        }
        if (u < 0.0) {
            return 0;
        }
        const int c = static_cast<int>(u);
        return c < n ? c : n - 1;
    }
    [[nodiscard]] std::int32_t cylindrical_cell(double x, double y, int k) const noexcept;

    GridSpec m_spec;
    double m_diameter;
    double m_length;
    int m_ni = 0;
    int m_nj = 0;
    int m_nz = 0;
    double m_x0 = 0.0;     ///< −D/2
    double m_h = 0.0;      ///< m
    double m_hz = 0.0;     ///< m
    double m_inv_h = 0.0;  ///< 1/m
    double m_inv_hz = 0.0; ///< 1/m
    double m_tol_h = 0.0;  ///< tolerance in cell units across
    double m_tol_z = 0.0;  ///< tolerance in cell units along z
};

} // namespace drumbeat::analyzer
