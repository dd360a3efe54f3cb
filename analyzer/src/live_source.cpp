#include "drumbeat/analyzer/live_source.hpp"

#include "drumbeat/analyzer/analysis_request.hpp"
#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/analyzer/particle_groups.hpp"
#include "drumbeat/schema/energy_floor.hpp"
#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <type_traits>

namespace drumbeat::analyzer {

namespace {

/// End of the open window while the run's end is unknown (finite, as TimeWindow requires).
constexpr double kOpenEnd = 1.0e300;

} // namespace

LiveSource::LiveSource(LiveSourceOptions options) : m_options(std::move(options)) {
    if (m_options.grids.empty()) {
        throw ConfigError("--grid", "no grid given; allowed: one or more --grid N or NxNxN'");
    }
    for (const auto& w : m_options.windows) {
        w.validate();
    }
    if (!std::isfinite(m_options.every)) {
        throw ConfigError(
            "--every",
            fmt::format("{} s; allowed: a finite number (<= 0: no reports)", m_options.every));
    }
}

LiveSource::~LiveSource() = default;

void LiveSource::on_progress(std::function<void(const LiveProgress&)> callback) {
    m_callback = std::move(callback);
}

const schema::RunMeta& LiveSource::meta() const {
    if (!m_meta) {
        throw IoError("live stream: no hello received yet, so the run is unknown");
    }
    return *m_meta;
}

void LiveSource::start(const schema::RunMeta& meta) {
    m_meta = std::make_unique<schema::RunMeta>(meta);
    m_grids.clear();
    for (const auto& spec : m_options.grids) {
        m_grids.emplace_back(spec, meta.drum_diameter, meta.drum_length);
    }
    const PairSelection selection(meta.pairs,
                                  m_options.pairs.empty() ? default_pairs(meta) : m_options.pairs);
    m_pair_names = selection.names();
    // The explicit windows, then (−∞, ∞): the running total and the whole-run result, whose
    // span [start, end) holds every item of the run by construction.
    std::vector<TimeWindow> windows = m_options.windows;
    windows.push_back({-kOpenEnd, kOpenEnd});
    m_accumulator =
        std::make_unique<RegionAccumulator>(m_grids, windows, selection, ParticleGroups(meta));
    if (m_options.report_si) {
        m_acnn = std::make_unique<AcnnIndex>(meta, m_options.acnn);
    }
}

void LiveSource::feed(const schema::DecodedMessage& message) {
    ++m_stats.messages;
    if (m_bye) {
        ++m_stats.ignored; // after bye: nothing more belongs to this run
        return;
    }
    if (!m_meta) {
        if (const auto* hello = std::get_if<schema::HelloMessage>(&message.body)) {
            start(hello->meta);
            m_tracker.observe(message.header);
        } else {
            ++m_stats.ignored;
        }
        return;
    }
    if (message.header.run_id != m_tracker.run_id()) {
        ++m_stats.foreign;
        return;
    }
    const std::uint64_t late_before = m_tracker.out_of_order();
    m_tracker.observe(message.header);
    m_stats.lost = m_tracker.lost();
    m_stats.out_of_order = m_tracker.out_of_order();
    if (m_tracker.out_of_order() != late_before) {
        return; // a duplicate or late message: its times would break the ordering
    }
    std::visit(
        [&](const auto& body) {
            using T = std::decay_t<decltype(body)>;
            if constexpr (std::is_same_v<T, schema::EventsMessage>) {
                add_events(body.batch);
            } else if constexpr (std::is_same_v<T, schema::FrameMessage>) {
                add_frame(body.frame);
            } else if constexpr (std::is_same_v<T, schema::ByeMessage>) {
                m_bye = body.totals;
                flush_held(whole_run() ? std::optional<double>(body.totals.end_time)
                                       : std::nullopt);
            }
            // hello (repeated, same run) and ledger: nothing to add.
        },
        message.body);
    maybe_report();
}

void LiveSource::check_events(const schema::EventBatch& batch) const {
    const auto refuse = [&](std::size_t k, const std::string& what) {
        throw SchemaMismatch(fmt::format("events message of {} events, record {}: {}; the "
                                         "message is dropped and the result marked incomplete",
                                         batch.size(), k, what));
    };
    const std::size_t pairs = m_meta->pairs.size();
    const schema::EnergyFloors floors = schema::energy_floors(*m_meta);
    const auto part_floor = static_cast<float>(floors.part);
    const auto total_floor = static_cast<float>(floors.total);
    double previous = m_have_event ? m_last_event : -HUGE_VAL;
    for (std::size_t k = 0; k < batch.events.size(); ++k) {
        const auto& e = batch.events[k];
        if (e.pair >= pairs) {
            refuse(k, fmt::format("pair index {}; allowed: 0..{} (the run's pair table has {} "
                                  "entries)",
                                  e.pair, static_cast<long long>(pairs) - 1, pairs));
        }
        if (!(e.time >= previous)) {
            refuse(k, fmt::format("time {} s before the previous event's {} s; allowed: "
                                  "non-decreasing times",
                                  e.time, previous));
        }
        previous = e.time;
        for (const float v : {e.energy_normal, e.energy_tangential, e.energy_rolling}) {
            if (!(v >= part_floor && v <= std::numeric_limits<float>::max())) {
                refuse(k, fmt::format("energy {} J of one mechanism; allowed: finite, >= {} "
                                      "(energy_floor.hpp: this run's floor)",
                                      v, part_floor));
            }
        }
        if (!(e.energy() >= total_floor)) {
            refuse(k, fmt::format("energy {} J; allowed: >= {} (energy_floor.hpp: this run's "
                                  "floor)",
                                  e.energy(), total_floor));
        }
    }
}

void LiveSource::add_events(const schema::EventBatch& batch) {
    const auto& ev = batch.events;
    if (ev.empty()) {
        return;
    }
    try {
        check_events(batch);
    } catch (const SchemaMismatch&) {
        ++m_stats.refused;
        throw;
    }
    m_stats.events += ev.size();
    m_have_event = true;
    m_last_event = ev.back().time;
    const double last = ev.back().time;
    if (!m_held_events.empty() && m_held_events.events.back().time < last) {
        m_accumulator->add(m_held_events);
        m_held_events.clear();
    }
    // Everything before the batch's last time is final; the events at that time wait.
    const auto cut =
        std::lower_bound(ev.begin(), ev.end(), last,
                         [](const schema::CollisionEvent& e, double t) { return e.time < t; });
    if (cut != ev.begin()) {
        schema::EventBatch head;
        head.events.assign(ev.begin(), cut);
        m_accumulator->add(head);
    }
    m_held_events.events.insert(m_held_events.events.end(), cut, ev.end());
    note_time(ev.front().time, last);
}

void LiveSource::add_frame(const schema::Frame& frame) {
    try {
        frame.validate(m_meta->particles.size());
    } catch (const SchemaMismatch&) {
        ++m_stats.refused;
        throw;
    }
    ++m_stats.frames;
    if (!m_held_frames.empty() && m_held_frames.back().time < frame.time) {
        for (const auto& f : m_held_frames) {
            m_accumulator->add(f);
        }
        m_held_frames.clear();
    }
    m_held_frames.push_back(frame);
    m_last_frame = frame;
    note_time(frame.time, frame.time);
}

void LiveSource::note_time(double first, double last) {
    if (!m_have_time) {
        m_start = first;
        m_latest = last;
        m_have_time = true;
        m_next_report = m_options.every > 0.0 ? m_start + m_options.every : 0.0;
        return;
    }
    m_start = std::min(m_start, first);
    m_latest = std::max(m_latest, last);
}

TimeWindow LiveSource::span() const noexcept {
    const double start = m_have_time ? m_start : 0.0;
    const double end = m_bye ? m_bye->end_time : m_latest;
    return {start, std::max(start, end)};
}

void LiveSource::flush_held(std::optional<double> before) {
    if (!m_accumulator) {
        return;
    }
    const auto keep = [&](double t) { return !before || t < *before; };
    if (!m_held_events.empty()) {
        schema::EventBatch rest;
        for (const auto& e : m_held_events.events) {
            if (keep(e.time)) {
                rest.events.push_back(e);
            }
        }
        m_accumulator->add(rest);
        m_held_events.clear();
    }
    for (const auto& f : m_held_frames) {
        if (keep(f.time)) {
            m_accumulator->add(f);
        }
    }
    m_held_frames.clear();
}

void LiveSource::finish_incomplete() {
    if (m_bye || m_incomplete_end) {
        return;
    }
    m_incomplete_end = true;
    // Without a bye the run ends at the latest time seen: held items at that time are outside
    // [0, latest) exactly as a replay of the same truncated log with that window would have it.
    flush_held(whole_run() ? std::optional<double>(m_latest) : std::nullopt);
}

LiveProgress LiveSource::progress() const {
    LiveProgress p;
    p.time = m_latest;
    const double elapsed = m_latest - span().t0;
    p.lost = m_tracker.lost();
    if (!m_accumulator) {
        return p;
    }
    const RegionTotals t = m_accumulator->totals(0, m_options.windows.size());
    p.events = t.selected_events;
    p.energy = t.selected_energy;
    const std::size_t n_run = m_accumulator->particles().counted_total();
    if (elapsed > 0.0 && n_run > 0) {
        p.total_rrte = p.energy / (static_cast<double>(n_run) * elapsed);
    }
    if (m_acnn && m_last_frame) {
        p.si = m_acnn->evaluate(*m_last_frame).si;
    }
    return p;
}

void LiveSource::maybe_report() {
    if (!(m_options.every > 0.0) || !m_accumulator || m_latest < m_next_report) {
        return;
    }
    const double start = span().t0;
    m_next_report =
        start + (std::floor((m_latest - start) / m_options.every) + 1.0) * m_options.every;
    if (m_callback) {
        m_callback(progress());
    }
}

std::vector<RrteResult> LiveSource::results() const {
    if (!m_accumulator) {
        throw IoError("live stream: no hello received, so there is no run to report");
    }
    std::vector<RrteResult> out;
    const std::size_t windows = whole_run() ? 1 : m_options.windows.size();
    const std::size_t n_run = m_accumulator->particles().counted_total();
    for (std::size_t g = 0; g < m_grids.size(); ++g) {
        for (std::size_t w = 0; w < windows; ++w) {
            RegionTotals t = m_accumulator->totals(g, w);
            if (whole_run()) {
                t.window = span();
            }
            out.push_back(compute_rrte(t, m_grids[g], m_pair_names, n_run, m_options.rrte));
        }
    }
    return out;
}

bool LiveSource::complete() const noexcept {
    return m_meta && m_bye && m_bye->complete && m_tracker.lost() == 0 &&
           m_tracker.first_sequence() == 0 && m_stats.refused == 0;
}

nlohmann::json LiveSource::result_json() const {
    nlohmann::json j = rrte_results_json(results(), m_meta->run_id);
    if (j.is_array()) {
        for (auto& r : j) {
            r["complete"] = complete();
        }
    } else {
        j["complete"] = complete();
    }
    return j;
}

nlohmann::json LiveSource::stream_json() const {
    if (!m_meta) {
        return {{"messages", m_stats.messages}, {"ignored", m_stats.ignored}, {"hello", false}};
    }
    nlohmann::json stream = {{"run_id", m_meta->run_id},
                             {"messages", m_stats.messages},
                             {"events_received", m_stats.events},
                             {"frames_received", m_stats.frames},
                             {"lost", m_tracker.lost()},
                             {"out_of_order", m_tracker.out_of_order()},
                             {"ignored", m_stats.ignored},
                             {"foreign", m_stats.foreign},
                             {"refused", m_stats.refused},
                             {"bye", m_bye.has_value()},
                             {"complete", complete()}};
    if (m_bye) {
        stream["end_time"] = m_bye->end_time;
        stream["sender_events"] = m_bye->events;
        stream["reason"] = m_bye->reason;
    }
    return stream;
}

nlohmann::json rrte_results_json(const std::vector<RrteResult>& results,
                                 const std::string& run_id) {
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& r : results) {
        arr.push_back(to_json(r));
        arr.back()["run"] = run_id;
    }
    if (arr.size() == 1) {
        return arr[0];
    }
    return arr;
}

} // namespace drumbeat::analyzer
