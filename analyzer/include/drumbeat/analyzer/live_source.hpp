#pragma once
/// @file live_source.hpp
/// Live analysis of a run as it streams (`drumbeat-analyze live`, docs/DESIGN.md §6): decoded
/// stream messages (docs/STREAM_PROTOCOL.md) go into the SAME RegionAccumulator that file replay
/// uses, so the final maps equal those of a replay of the recorded log, number for number.
///
/// Socket-agnostic: the caller receives messages (recorder::StreamReceiver, or anything else)
/// and hands each to feed(). Stream semantics:
///   * messages before the first `hello` are counted (`ignored`) and dropped (a SUB that joined
///     late waits for a repeated hello); a repeated hello of the same run id is a no-op;
///     messages of another run id are counted (`foreign`) and dropped;
///   * sequence gaps are counted through schema::WireSequenceTracker (`lost`); a result built
///     after gaps is marked incomplete (`"complete": false`);
///   * `bye` ends the run: its end_time closes the default window.
///
/// Windows: explicit windows [t0, t1) as given; without any, the whole run's span [start, T)
/// as FileSource defines it: start = the earliest event or frame time, T = the bye's end_time
/// (or, without bye, the latest time seen). To give exactly the replay's sums while T is still
/// unknown, the accumulator runs on (−∞, ∞) and the
/// events (and frames) at the latest time seen so far are held back until a later time arrives;
/// at `bye` the held ones with t < T are added and those at t >= T dropped (T >= every time of
/// the stream, the sender's contract). The per-cell sums are sequential in event order, so the
/// batching of the stream does not change a single bit of them.
///
/// Running view: every `every` seconds of simulated time a LiveProgress goes to the callback:
///   total RRTE so far = selected energy in [start, t) / (N_run · (t − start))  (W per particle,
///                       first grid; the held-back events at t not yet included)
///   SI = ACNN index (R1 by default) of the latest frame.
#include "drumbeat/analyzer/acnn_index.hpp"
#include "drumbeat/analyzer/grid.hpp"
#include "drumbeat/analyzer/region_accumulator.hpp"
#include "drumbeat/analyzer/rrte.hpp"
#include "drumbeat/analyzer/time_window.hpp"
#include "drumbeat/schema/wire_message.hpp"
#include "drumbeat/schema/wire_sequence_tracker.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace drumbeat::analyzer {

struct LiveSourceOptions {
    std::vector<GridSpec> grids{GridSpec{}}; ///< at least one (default 20)
    std::vector<TimeWindow> windows;         ///< empty = the whole run [0, end_time)
    std::string pairs; ///< PairSelection list; empty: default_pairs (media with abrasive)
    RrteOptions rrte;
    double every = 1.0;    ///< s of simulated time between progress reports; <= 0: none
    bool report_si = true; ///< compute SI of the latest frame in each progress report
    AcnnOptions acnn;      ///< SI options (its grid: slabs)
};

struct LiveProgress {
    double time = 0.0;        ///< s, latest simulated time seen
    std::uint64_t events = 0; ///< selected events in [0, time) on the first grid
    double energy = 0.0;      ///< J of those
    std::optional<double> total_rrte;
    std::optional<double> si;
    std::uint64_t lost = 0; ///< messages lost so far
};

struct LiveStats {
    std::uint64_t messages = 0;     ///< messages fed
    std::uint64_t ignored = 0;      ///< before the first hello
    std::uint64_t foreign = 0;      ///< of another run id
    std::uint64_t lost = 0;         ///< sequence gaps (messages)
    std::uint64_t out_of_order = 0; ///< duplicate or late messages (dropped)
    std::uint64_t events = 0;       ///< events received and added
    std::uint64_t frames = 0;       ///< frames received
    std::uint64_t refused = 0;      ///< messages dropped for bad contents (feed threw)
};

class LiveSource {
public:
    /// Throws ConfigError for no grid, an invalid window, every <= 0 is allowed (no reports).
    explicit LiveSource(LiveSourceOptions options);
    ~LiveSource();
    LiveSource(const LiveSource&) = delete;
    LiveSource& operator=(const LiveSource&) = delete;

    void on_progress(std::function<void(const LiveProgress&)> callback);

    /// Feeds one message. Throws ConfigError when the hello's run cannot be analysed with the
    /// options (unknown pair name), SchemaMismatch for contents the recorder would refuse too —
    /// a frame that does not match the particle table, an events message with a pair index
    /// outside the run's pair table, a time before the previous event's, an energy that is
    /// negative or not finite (the message is then dropped whole: nothing of it was added;
    /// stats().refused counts it and the result is incomplete).
    void feed(const schema::DecodedMessage& message);

    [[nodiscard]] bool started() const noexcept { return m_meta != nullptr; }
    [[nodiscard]] bool finished() const noexcept { return m_bye.has_value(); }
    [[nodiscard]] const schema::RunMeta& meta() const; ///< throws IoError before hello
    [[nodiscard]] const LiveStats& stats() const noexcept { return m_stats; }
    /// Latest simulated time seen (events or frames), s.
    [[nodiscard]] double latest_time() const noexcept { return m_latest; }
    /// [start, end) of the run as seen so far (end = bye end_time once it came).
    [[nodiscard]] TimeWindow span() const noexcept;
    [[nodiscard]] LiveProgress progress() const;

    /// Ends the run without bye (sender gone, timeout): the held-back items are added and the
    /// default window closes at latest_time(). No-op after bye.
    void finish_incomplete();

    /// One RRTE result per (grid, window), grid-major. Before the run is finished the default
    /// window ends at latest_time(). Throws IoError before hello.
    [[nodiscard]] std::vector<RrteResult> results() const;
    /// The stream carried the whole run: a bye saying complete, no gap, joined at sequence 0,
    /// no message refused.
    [[nodiscard]] bool complete() const noexcept;
    /// The `rrte` JSON of results() (rrte_results_json: the format of `drumbeat-analyze rrte`),
    /// each result with "complete": complete().
    [[nodiscard]] nlohmann::json result_json() const;
    /// What arrived: run id, messages, events, frames, lost, out_of_order, ignored, foreign,
    /// refused, bye, complete (complete()), end_time, reason.
    [[nodiscard]] nlohmann::json stream_json() const;

private:
    void start(const schema::RunMeta& meta);
    /// SchemaMismatch naming the first record the recorder would refuse.
    void check_events(const schema::EventBatch& batch) const;
    void add_events(const schema::EventBatch& batch);
    void add_frame(const schema::Frame& frame);
    void flush_held(std::optional<double> before);
    void note_time(double first, double last);
    void maybe_report();
    [[nodiscard]] bool whole_run() const noexcept { return m_options.windows.empty(); }

    LiveSourceOptions m_options;
    std::unique_ptr<schema::RunMeta> m_meta;
    std::unique_ptr<RegionAccumulator> m_accumulator;
    std::unique_ptr<AcnnIndex> m_acnn;
    std::vector<Grid> m_grids;
    std::vector<std::string> m_pair_names;
    schema::WireSequenceTracker m_tracker;
    schema::EventBatch m_held_events; ///< events at the latest event time
    std::vector<schema::Frame> m_held_frames;
    std::optional<schema::Frame> m_last_frame;
    std::optional<schema::StreamTotals> m_bye;
    bool m_incomplete_end = false;
    bool m_have_time = false;
    bool m_have_event = false;
    double m_last_event = 0.0; ///< time of the last event added
    double m_start = 0.0;
    double m_latest = 0.0;
    double m_next_report = 0.0;
    LiveStats m_stats;
    std::function<void(const LiveProgress&)> m_callback;
};

/// The JSON of RRTE results as `drumbeat-analyze rrte` prints them: to_json(RrteResult) plus
/// "run": run_id, one object when there is one result, else an array in grid-major order.
[[nodiscard]] nlohmann::json rrte_results_json(const std::vector<RrteResult>& results,
                                               const std::string& run_id);

} // namespace drumbeat::analyzer
