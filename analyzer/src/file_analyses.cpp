#include "drumbeat/analyzer/file_analyses.hpp"

#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/analyzer/particle_groups.hpp"
#include "drumbeat/analyzer/region_accumulator.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/json_text.hpp"
#include "drumbeat/schema/run_meta_json.hpp"
#include "drumbeat/schema/run_provenance.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace drumbeat::analyzer {

nlohmann::json run_info_json(const FileSource& src) {
    const auto& meta = src.meta();
    const auto& reader = src.reader();
    std::vector<std::uint64_t> per_pair(meta.pairs.size(), 0);
    schema::EventBatch batch;
    constexpr std::uint64_t kRows = 1u << 20;
    for (std::uint64_t row = 0; row < reader.event_count(); row += kRows) {
        const auto n = static_cast<std::size_t>(std::min(kRows, reader.event_count() - row));
        // The reader refuses a pair index outside the table (a corrupt file).
        reader.read_events(row, n, schema::event_columns::pair, batch);
        for (const auto& e : batch.events) {
            ++per_pair[e.pair];
        }
    }
    nlohmann::json scene_name = nullptr;
    try {
        // The file's scene text comes from outside: the project's parser bounds its depth.
        const auto scene = schema::parse_json_text(meta.scene_json, "/meta/scene");
        if (scene.is_object() && scene.contains("name") && scene["name"].is_string()) {
            scene_name = scene["name"];
        }
    } catch (const ConfigError&) {
        scene_name = nullptr; // a scene that is not JSON has no name to show
    }
    std::vector<std::uint64_t> per_species(meta.species.size(), 0);
    for (const auto s : meta.particles.species) {
        if (s < per_species.size()) {
            ++per_species[s];
        }
    }
    nlohmann::json species = nlohmann::json::array();
    for (std::size_t k = 0; k < meta.species.size(); ++k) {
        nlohmann::json row = schema::species_to_json(meta.species[k]);
        row["particles"] = per_species[k];
        species.push_back(std::move(row));
    }
    nlohmann::json pairs = nlohmann::json::array();
    for (std::size_t k = 0; k < meta.pairs.size(); ++k) {
        pairs.push_back({{"index", k}, {"name", meta.pairs[k].name}, {"events", per_pair[k]}});
    }
    const auto span = src.span();
    const auto& ft = src.frame_times();
    nlohmann::json info = {
        {"file", src.path().string()},
        {"run_id", meta.run_id},
        {"scene", scene_name},
        {"schema_version", meta.schema_version},
        {"software_version", meta.software_version},
        {"seed", meta.seed},
        {"drum",
         {{"diameter", meta.drum_diameter},
          {"length", meta.drum_length},
          {"speed", meta.drum_speed},
          {"speed_rpm", meta.drum_speed * 60.0 / (2.0 * std::numbers::pi)}}},
        {"species", species},
        {"particles", meta.particles.size()},
        {"pairs", pairs},
        {"events", reader.event_count()},
        {"time_span", {span.t0, span.t1}},
        {"end_time", reader.end_time()},
        {"frames",
         {{"count", ft.size()},
          {"first", ft.empty() ? nlohmann::json(nullptr) : nlohmann::json(ft.front())},
          {"last", ft.empty() ? nlohmann::json(nullptr) : nlohmann::json(ft.back())},
          {"interval", meta.frame_interval}}},
        {"segment_interval", meta.segment_interval},
        {"complete", reader.complete()}};
    // A run made by `drumbeat-analyze import` says where it came from (docs/IMPORT.md).
    if (const auto from = schema::read_import_provenance(src.path())) {
        try {
            info["imported_from"] = schema::parse_json_text(*from, "/meta imported_from");
        } catch (const ConfigError&) {
            info["imported_from"] = *from; // not JSON: shown as the text it is
        }
    }
    return info;
}

std::vector<RrteResult> rrte_pass(const FileSource& src, const AnalysisRequest& req,
                                  std::vector<RrteField>* fields, unsigned threads) {
    const auto& meta = src.meta();
    std::vector<Grid> grids;
    for (const auto& s : req.grids) {
        grids.emplace_back(s, meta.drum_diameter, meta.drum_length);
    }
    const ParticleGroups groups(meta);
    const PairSelection pairs(meta.pairs, req.pair_list);
    RegionAccumulator acc(grids, req.windows, pairs, groups);
    src.replay(acc, FileSource::kDefaultBatchRows, threads);
    std::vector<RrteResult> out;
    for (std::size_t g = 0; g < acc.grids().size(); ++g) {
        for (std::size_t w = 0; w < acc.windows().size(); ++w) {
            const RegionTotals totals = acc.totals(g, w);
            out.push_back(compute_rrte(totals, acc.grids()[g], req.pair_names,
                                       groups.counted_total(), req.rrte));
            if (fields != nullptr) {
                fields->push_back(compute_rrte_field(totals, out.back()));
            }
        }
    }
    return out;
}

std::vector<std::uint64_t> frames_of_windows(const FileSource& src,
                                             const std::vector<std::string>& windows) {
    if (windows.empty()) {
        std::vector<std::uint64_t> all(src.frame_times().size());
        for (std::size_t k = 0; k < all.size(); ++k) {
            all[k] = k;
        }
        return all;
    }
    std::vector<TimeWindow> parsed;
    for (const auto& w : windows) {
        parsed.push_back(parse_window(w));
        check_window_in_run(parsed.back(), src.span(), src.path().string());
    }
    return src.frames_in(parsed);
}

std::optional<std::size_t> nearest_frame(const std::vector<double>& times, double t) {
    if (times.empty()) {
        return std::nullopt;
    }
    auto it = std::lower_bound(times.begin(), times.end(), t);
    if (it == times.end() ||
        (it != times.begin() && std::fabs(*(it - 1) - t) <= std::fabs(*it - t))) {
        --it;
    }
    return static_cast<std::size_t>(it - times.begin());
}

} // namespace drumbeat::analyzer
