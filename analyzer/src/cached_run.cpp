#include "drumbeat/analyzer/cached_run.hpp"

#include "drumbeat/analyzer/file_source.hpp"
#include "drumbeat/schema/event_batch.hpp"

#include <algorithm>

namespace drumbeat::analyzer {

CachedRun CachedRun::load(const std::filesystem::path& path) {
    const FileSource src = FileSource::open(path);
    const schema::RunFileReader& reader = src.reader();
    CachedRun run;
    run.m_path = path;
    run.m_meta = src.meta();
    run.m_complete = reader.complete();
    run.m_end_time = reader.end_time();
    run.m_span = src.span();
    const std::uint64_t n = reader.event_count();
    run.m_time.reserve(n);
    run.m_position.reserve(3 * n);
    run.m_pair.reserve(n);
    run.m_energy.reserve(n);
    schema::EventBatch batch;
    constexpr std::size_t kChunk = 1u << 20;
    for (std::uint64_t row = 0; row < n; row += kChunk) {
        const auto count = static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, n - row));
        reader.read_events(row, count, schema::event_columns::analysis, batch);
        for (const auto& e : batch.events) {
            run.m_time.push_back(e.time);
            run.m_position.insert(run.m_position.end(), e.position, e.position + 3);
            run.m_pair.push_back(e.pair);
            run.m_energy.push_back(e.energy());
        }
    }
    const std::uint64_t frames = reader.frame_count();
    run.m_frames.reserve(frames);
    for (std::uint64_t k = 0; k < frames; ++k) {
        run.m_frames.push_back(reader.read_frame(k));
    }
    return run;
}

std::size_t CachedRun::bytes() const noexcept {
    std::size_t b = m_time.size() * sizeof(double) + m_position.size() * sizeof(float) +
                    m_pair.size() + m_energy.size() * sizeof(float);
    for (const auto& f : m_frames) {
        b += sizeof(schema::Frame) + (f.position.size() + f.velocity.size()) * sizeof(float);
    }
    b += m_meta.scene_json.size() + m_meta.particles.size() * (1 + sizeof(float));
    return b + sizeof(CachedRun);
}

std::vector<std::size_t> CachedRun::frames_in(const std::vector<TimeWindow>& windows) const {
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k < m_frames.size(); ++k) {
        const double t = m_frames[k].time;
        if (std::any_of(windows.begin(), windows.end(),
                        [t](const TimeWindow& w) { return w.contains(t); })) {
            out.push_back(k);
        }
    }
    return out;
}

std::uint64_t CachedRun::replay(RegionAccumulator& accumulator, std::size_t batch_rows) const {
    std::uint64_t delivered = 0;
    schema::EventBatch batch;
    batch.events.reserve(batch_rows);
    for (const TimeWindow& span : FileSource::merge(accumulator.windows())) {
        const auto lo = static_cast<std::size_t>(
            std::lower_bound(m_time.begin(), m_time.end(), span.t0) - m_time.begin());
        const auto hi = static_cast<std::size_t>(
            std::lower_bound(m_time.begin() + static_cast<std::ptrdiff_t>(lo), m_time.end(),
                             span.t1) -
            m_time.begin());
        for (std::size_t r0 = lo; r0 < hi; r0 += batch_rows) {
            const std::size_t r1 = std::min(hi, r0 + batch_rows);
            batch.events.resize(r1 - r0);
            for (std::size_t r = r0; r < r1; ++r) {
                schema::CollisionEvent& e = batch.events[r - r0];
                e = schema::CollisionEvent{};
                e.time = m_time[r];
                e.position[0] = m_position[3 * r];
                e.position[1] = m_position[3 * r + 1];
                e.position[2] = m_position[3 * r + 2];
                e.pair = m_pair[r];
                e.energy_normal = m_energy[r]; // energy() == the stored total exactly
            }
            accumulator.add(batch);
            delivered += r1 - r0;
        }
    }
    for (const std::size_t k : frames_in(accumulator.windows())) {
        accumulator.add(m_frames[k]);
    }
    return delivered;
}

} // namespace drumbeat::analyzer
