#pragma once
/// @file region_accumulator.hpp
/// One pass over a run's events and frames filling several grids × several windows (docs/DESIGN.md
/// §6).
///
/// Per (grid g, window w) and cell c:
///   energy[c]    = Σ e_k  over events k with pair ∈ selection, t0 <= t_k < t1, cell(x_k) = c  (J)
///   events[c]    = number of those events
///   occupancy[c] = Σ over frames f with t0 <= t_f < t1 of the number of media + abrasive
///                  particles whose centre lies in c (divide by `frames` for the time average)
/// e_k is the event's total energy (CollisionEvent::energy(), the float sum stored on disk as
/// /events/energy), accumulated in double. Selected events outside the grid are counted in
/// outside_events / outside_energy, not in any cell.
///
/// Feeding: add(EventBatch) with events in time order inside the batch (the schema contract),
/// add(Frame) once per frame. Replay and live sources call the same two functions, in any
/// interleaving, so both give identical sums. Per batch, the selected events in the union of the
/// windows are compacted once, branch-free, for every grid (position and energy); each grid then
/// computes the cell of every selected event, and each window adds the cells of its own
/// sub-range, found by binary search on time. Every cell's sums are added in event order, so
/// neither the batch boundaries nor the threads change a bit of them.
#include "drumbeat/analyzer/grid.hpp"
#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/analyzer/particle_groups.hpp"
#include "drumbeat/analyzer/time_window.hpp"
#include "drumbeat/schema/event_batch.hpp"
#include "drumbeat/schema/event_column_batch.hpp"
#include "drumbeat/schema/frame.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace drumbeat::analyzer {

/// Sums of one (grid, window) pair.
struct RegionTotals {
    TimeWindow window;
    std::vector<double> energy;           ///< J per cell
    std::vector<std::uint64_t> events;    ///< events per cell
    std::vector<std::uint64_t> occupancy; ///< particle·frames per cell
    std::uint64_t frames = 0;             ///< frames inside the window
    std::uint64_t selected_events = 0;    ///< Σ events (inside the grid)
    double selected_energy = 0.0;         ///< Σ energy (inside the grid), J
    std::uint64_t outside_events = 0;     ///< selected events outside the grid
    double outside_energy = 0.0;          ///< J
    std::uint64_t outside_particles = 0;  ///< particle·frames outside the grid
};

/// Consecutive events' analysis columns, read in place (the layout of EventColumnBatch: time
/// s, position m x y z per event, pair index, total energy J; times non-decreasing).
struct EventColumnView {
    const double* time = nullptr;
    const float* position = nullptr;
    const std::uint8_t* pair = nullptr;
    const float* energy = nullptr;
    std::size_t size = 0;
};

class RegionAccumulator {
public:
    /// Throws ConfigError for an empty grid or window list or an invalid window.
    RegionAccumulator(std::vector<Grid> grids, std::vector<TimeWindow> windows,
                      const PairSelection& pairs, ParticleGroups particles);

    /// Adds the events of a batch (converted to columns, then as below).
    void add(const schema::EventBatch& batch);
    /// Adds the events of a column batch: the file replay's fast path, same result.
    void add(const schema::EventColumnBatch& batch);
    /// The same for columns held elsewhere (the service's cached runs), without a copy.
    void add(const EventColumnView& rows);
    /// Throws SchemaMismatch unless the frame holds one position per particle of the table.
    void add(const schema::Frame& frame);
    /// Bins the grids of each column batch on up to `threads` threads (grid g on one thread,
    /// its sums in the same order as with one thread: bit for bit the same result). 1 (the
    /// default): all on the calling thread.
    void set_threads(unsigned threads) noexcept { m_threads = threads < 1 ? 1 : threads; }
    /// Adds per-cell sums made elsewhere (the service's CachedBinner) to grid g, window w:
    /// `energy` and `events` hold cell_count() + 1 entries, the last the outside ones; `seen`
    /// is added to events_seen(). A slot still at zero takes the sums bit for bit.
    void add_cell_sums(std::size_t grid, std::size_t window, const std::vector<double>& energy,
                       const std::vector<std::uint64_t>& events);
    void add_seen(std::uint64_t events) noexcept { m_events_seen += events; }
    /// selected_pairs()[p] is 1 when pair index p is selected, else 0.
    [[nodiscard]] const std::array<std::uint8_t, 256>& selected_pairs() const noexcept {
        return m_selected;
    }

    [[nodiscard]] const std::vector<Grid>& grids() const noexcept { return m_grids; }
    [[nodiscard]] const std::vector<TimeWindow>& windows() const noexcept { return m_windows; }
    [[nodiscard]] const ParticleGroups& particles() const noexcept { return m_particles; }
    /// Events seen (all pairs, all times) and frames seen.
    [[nodiscard]] std::uint64_t events_seen() const noexcept { return m_events_seen; }
    [[nodiscard]] std::uint64_t frames_seen() const noexcept { return m_frames_seen; }

    /// The sums of grid g and window w (copies, trimmed to the grid's cells).
    [[nodiscard]] RegionTotals totals(std::size_t grid, std::size_t window) const;

private:
    struct Slot {
        std::vector<double> energy;           ///< cells + 1: [cells] outside
        std::vector<std::uint64_t> events;    ///< same layout
        std::vector<std::uint64_t> occupancy; ///< cells + 1: [cells] outside
        std::uint64_t frames = 0;
    };
    [[nodiscard]] Slot& slot(std::size_t g, std::size_t w) {
        return m_slots[g * m_windows.size() + w];
    }

    std::vector<Grid> m_grids;
    std::vector<TimeWindow> m_windows;
    std::array<std::uint8_t, 256> m_selected{};
    ParticleGroups m_particles;
    std::vector<Slot> m_slots;
    std::uint64_t m_events_seen = 0;
    std::uint64_t m_frames_seen = 0;
    /// Scratch of one grid's binning of one batch (one per thread).
    struct Scratch {
        std::vector<std::int32_t> cell;
    };
    /// Compacts the selected events of `batch` between the cuts (m_lo, m_hi, m_cuts set for it)
    /// into m_sel_position, m_sel_energy, m_cut_pos: shared by every grid.
    void select(const EventColumnView& rows);
    /// Bins grid g of the selected events with `scratch`.
    void add_grid(std::size_t g, Scratch& scratch);

    unsigned m_threads = 1;
    // Scratch of one batch (reused).
    schema::EventColumnBatch m_columns;
    std::vector<float> m_sel_position;  ///< selected events, 3 per event
    std::vector<float> m_sel_energy;    ///< selected events
    std::vector<std::size_t> m_cut_pos; ///< compacted position at each cut
    std::vector<Scratch> m_scratch;     ///< one per thread
    std::vector<std::int32_t> m_cell;   ///< frames
    std::vector<std::size_t> m_lo;
    std::vector<std::size_t> m_hi;
    std::vector<std::size_t> m_cuts; ///< sorted window ends inside the batch
};

} // namespace drumbeat::analyzer
