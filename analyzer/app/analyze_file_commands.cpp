/// drumbeat-analyze info, rrte and compare (docs/DESIGN.md §7, docs/ANALYZER_CLI.md).
#include "analyze_options.hpp"
#include "commands.hpp"
#include "drumbeat/analyzer/file_analyses.hpp"
#include "drumbeat/analyzer/output_file.hpp"
#include "drumbeat/analyzer/pair_selection.hpp"
#include "drumbeat/analyzer/particle_groups.hpp"
#include "drumbeat/analyzer/region_accumulator.hpp"
#include "drumbeat/analyzer/rrte.hpp"
#include "drumbeat/analyzer/rrte_csv_output.hpp"
#include "drumbeat/analyzer/rrte_h5_output.hpp"
#include "drumbeat/analyzer/rrte_xdmf_output.hpp"
#include "drumbeat/schema/error.hpp"

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <sstream>

namespace drumbeat::analyzer::app {

namespace {

using Formats = std::vector<OutputFormat>;
const Formats kMapFormats{OutputFormat::json, OutputFormat::csv, OutputFormat::h5};

struct RunArgs {
    std::vector<std::string> runs;
    AnalysisOptions options;
    unsigned threads = 0; ///< --threads of rrte and compare: 0 = every core
};

/// --threads N of the commands that replay events (FileSource::replay).
void add_threads_option(CLI::App& sub, unsigned& threads) {
    sub.add_option("--threads", threads,
                   "threads reading and binning the events (default 0: every core); the maps "
                   "are bit for bit the same for any N")
        ->check(CLI::Range(0u, 1024u));
}

// ---- info -------------------------------------------------------------------------------------

std::string info_text(const nlohmann::json& j) {
    std::ostringstream s;
    s << "file            " << j["file"].get<std::string>() << "\n";
    s << "run id          " << j["run_id"].get<std::string>() << "\n";
    s << "scene           " << (j["scene"].is_string() ? j["scene"].get<std::string>() : "-")
      << "\n";
    s << "schema version  " << j["schema_version"] << "; software " << j["software_version"]
      << "\n";
    s << fmt::format("drum            D = {} m, L = {} m, {:.4g} rpm\n",
                     j["drum"]["diameter"].get<double>(), j["drum"]["length"].get<double>(),
                     j["drum"]["speed_rpm"].get<double>());
    for (const auto& sp : j["species"]) {
        s << fmt::format("species         {} ({}), d = {} m, {} particles\n",
                         sp["name"].get<std::string>(), sp["role"].get<std::string>(),
                         sp["diameter"].get<double>(), sp["particles"].get<std::uint64_t>());
    }
    s << "particles       " << j["particles"] << "\n";
    s << "events          " << j["events"] << "\n";
    for (const auto& p : j["pairs"]) {
        s << fmt::format("  {:<22} {}\n", p["name"].get<std::string>(),
                         p["events"].get<std::uint64_t>());
    }
    s << fmt::format("time span       [{}, {}) s\n", j["time_span"][0].get<double>(),
                     j["time_span"][1].get<double>());
    s << "frames          " << j["frames"]["count"] << "\n";
    s << "complete        " << (j["complete"].get<bool>() ? "yes" : "no") << "\n";
    return s.str();
}

void run_info(const RunArgs& a) {
    const auto format =
        parse_format(a.options.format, {OutputFormat::json, OutputFormat::text, OutputFormat::h5});
    const auto src = open_run(a.runs.at(0));
    const auto j = run_info_json(src);
    if (format == OutputFormat::text) {
        emit(info_text(j), a.options.out);
    } else {
        emit_result(j, format, a.options.out);
    }
}

// ---- rrte -------------------------------------------------------------------------------------

/// Every (grid, window) result of one run, grid-major, from one pass over the events; with
/// `fields`, also each result's 3-D field (for the HDF5/XDMF export).
std::vector<RrteResult> rrte_of(const FileSource& src, const AnalysisRequest& req, unsigned threads,
                                std::vector<RrteField>* fields = nullptr) {
    warn_grid_sizes(make_grids(req.grids, src.meta()), ParticleGroups(src.meta()).media_diameter());
    warn_windows(req.windows, src, req.rrte.normalize == Normalize::region);
    return rrte_pass(src, req, fields, threads);
}

void run_rrte(const RunArgs& a) {
    const auto src = open_run(a.runs.at(0));
    const auto req = resolve(a.options, src.meta(), src.span(), src.path().string(), kMapFormats);
    if (req.format == OutputFormat::h5 && std::filesystem::path(req.out).extension() == ".xmf") {
        throw ConfigError("--out", fmt::format("{}: --format h5 writes FILE.h5 and its ParaView "
                                               "sidecar FILE.xmf; give the .h5 name",
                                               req.out));
    }
    std::vector<RrteField> fields;
    const auto results =
        rrte_of(src, req, a.threads, req.format == OutputFormat::h5 ? &fields : nullptr);
    if (req.format == OutputFormat::csv) {
        std::ostringstream s;
        RrteCsvOutput::write(s, results);
        emit(s.str(), req.out);
    } else if (req.format == OutputFormat::h5) {
        // MAPS.h5 and its ParaView description MAPS.xmf (the 3-D fields, sliceable).
        const FieldGeometry geometry{src.meta().drum_diameter, src.meta().drum_length};
        const std::filesystem::path h5 = req.out;
        std::filesystem::path xmf = h5;
        xmf.replace_extension(".xmf");
        // Both files whole or neither (a full disk leaves nothing behind).
        OutputFile h5_file(h5);
        OutputFile xmf_file(xmf);
        RrteH5Output::write(h5_file.temp_path(), results, fields, geometry, src.meta().run_id,
                            src.path().string(), src.reader().complete());
        RrteXdmfOutput::write(xmf_file.temp_path(), h5.filename().string(), results, geometry);
        h5_file.commit();
        xmf_file.commit();
    } else {
        nlohmann::json j = nlohmann::json::array();
        for (const auto& r : results) {
            j.push_back(to_json(r));
            j.back()["run"] = src.meta().run_id;
        }
        mark_complete(j, src.reader().complete());
        emit(results.size() == 1 ? j[0] : j, req.out);
    }
}

// ---- compare ----------------------------------------------------------------------------------

struct Entry {
    std::string run;
    std::string run_id;
    bool complete = true;
    std::size_t grid = 0;
    RrteResult result;
};

MapRows difference(const MapRows& a, const MapRows& b) {
    MapRows d = b;
    for (std::size_t i = 0; i < d.size(); ++i) {
        for (std::size_t j = 0; j < d[i].size(); ++j) {
            const auto& x = a[i][j];
            const auto& y = b[i][j];
            d[i][j] = x && y ? std::optional<double>(*y - *x) : std::nullopt;
        }
    }
    return d;
}

nlohmann::json rows_json(const MapRows& rows) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& row : rows) {
        nlohmann::json r = nlohmann::json::array();
        for (const auto& v : row) {
            r.push_back(v ? nlohmann::json(*v) : nlohmann::json(nullptr));
        }
        out.push_back(std::move(r));
    }
    return out;
}

void run_compare(const RunArgs& a) {
    std::vector<Entry> entries;
    for (const auto& run : a.runs) {
        const auto src = open_run(run);
        const auto req =
            resolve(a.options, src.meta(), src.span(), src.path().string(), kMapFormats);
        const auto results = rrte_of(src, req, a.threads);
        for (std::size_t k = 0; k < results.size(); ++k) {
            entries.push_back({run, src.meta().run_id, src.reader().complete(),
                               k / req.windows.size(), results[k]});
        }
    }
    const std::size_t windows_or_runs =
        entries.size() /
        std::max<std::size_t>(1, a.options.grids.empty() ? 1 : a.options.grids.size());
    if (windows_or_runs < 2) {
        throw ConfigError("--window", "compare needs at least two windows or two runs "
                                      "(e.g. --window 2:4 --window 6:8)");
    }
    const auto format = parse_format(a.options.format, kMapFormats);
    nlohmann::json jentries = nlohmann::json::array();
    nlohmann::json jdiff = nlohmann::json::array();
    std::ostringstream csv;
    csv << "item,run,grid,window,map,i,j_or_z,value\n";
    const auto csv_rows = [&](const std::string& item, const std::string& run, const RrteResult& r,
                              const MapRows& map, const char* name) {
        for (std::size_t i = 0; i < map.size(); ++i) {
            for (std::size_t j = 0; j < map[i].size(); ++j) {
                csv << item << ',' << run << ',' << RrteCsvOutput::grid_label(r) << ','
                    << RrteCsvOutput::window_label(r.window) << ',' << name << ',' << i << ',' << j
                    << ',' << csv_value(map[i][j]) << '\n';
            }
        }
    };
    std::vector<std::size_t> base_of_grid;
    for (std::size_t k = 0; k < entries.size(); ++k) {
        const auto& e = entries[k];
        auto j = to_json(e.result);
        j["index"] = k;
        j["run"] = e.run;
        j["run_id"] = e.run_id;
        j["complete"] = e.complete;
        jentries.push_back(std::move(j));
        csv_rows(std::to_string(k), e.run, e.result, e.result.radial, "radial");
        csv_rows(std::to_string(k), e.run, e.result, e.result.axial_map, "axial");
        if (e.grid >= base_of_grid.size()) {
            base_of_grid.resize(e.grid + 1, entries.size());
        }
        if (base_of_grid[e.grid] == entries.size()) {
            base_of_grid[e.grid] = k;
            continue;
        }
        const auto& b = entries[base_of_grid[e.grid]];
        if (b.result.n != e.result.n || b.result.n_j != e.result.n_j ||
            b.result.axial != e.result.axial) {
            throw ConfigError("--grid",
                              fmt::format("runs {} and {} give different grids ({} and "
                                          "{}); give --grid NxNxN' to compare them",
                                          b.run, e.run, RrteCsvOutput::grid_label(b.result),
                                          RrteCsvOutput::grid_label(e.result)));
        }
        const auto dr = difference(b.result.radial, e.result.radial);
        const auto da = difference(b.result.axial_map, e.result.axial_map);
        const auto& t0 = b.result.total_rrte;
        const auto& t1 = e.result.total_rrte;
        jdiff.push_back({{"first", base_of_grid[e.grid]},
                         {"second", k},
                         {"grid", to_json(e.result)["grid"]},
                         {"total_rrte", t0 && t1 ? nlohmann::json(*t1 - *t0) : nullptr},
                         {"radial", rows_json(dr)},
                         {"axial", rows_json(da)}});
        const std::string item = fmt::format("{}-{}", k, base_of_grid[e.grid]);
        csv_rows(item, e.run, e.result, dr, "radial_diff");
        csv_rows(item, e.run, e.result, da, "axial_diff");
    }
    if (format == OutputFormat::csv) {
        emit(csv.str(), a.options.out);
    } else {
        const bool all_complete =
            std::all_of(entries.begin(), entries.end(), [](const Entry& e) { return e.complete; });
        emit_result(nlohmann::json{{"entries", jentries},
                                   {"differences", jdiff},
                                   {"complete", all_complete}},
                    format, a.options.out);
    }
}

CLI::App* file_command(CLI::App& app, const char* name, const char* help,
                       std::shared_ptr<RunArgs>& args) {
    args = std::make_shared<RunArgs>();
    auto* sub = app.add_subcommand(name, help);
    return sub;
}

} // namespace

void add_info_command(CLI::App& app) {
    std::shared_ptr<RunArgs> a;
    auto* sub = file_command(app, "info",
                             "what a run file holds: meta, pairs with event counts, "
                             "particles, time span, frames",
                             a);
    sub->add_option("run", a->runs, "run file (HDF5)")->required()->expected(1);
    sub->add_option("--format", a->options.format, "json|text (default json)");
    sub->add_option("--out", a->options.out, "output file (default stdout)")->check(output_path());
    sub->callback([a] { run_info(*a); });
}

void add_rrte_command(CLI::App& app) {
    std::shared_ptr<RunArgs> a;
    auto* sub = file_command(app, "rrte",
                             "RRTE maps (radial and axial sections) for each grid and "
                             "window, in one pass over the events",
                             a);
    sub->add_option("run", a->runs, "run file (HDF5)")->required()->expected(1);
    add_common_options(*sub, a->options, opt::all, "json|csv|h5");
    add_threads_option(*sub, a->threads);
    sub->callback([a] { run_rrte(*a); });
}

void add_compare_command(CLI::App& app) {
    std::shared_ptr<RunArgs> a;
    auto* sub = file_command(app, "compare",
                             "RRTE of several windows and/or runs side by side, "
                             "with difference maps (each minus the first)",
                             a);
    sub->add_option("runs", a->runs, "run files (HDF5), one or more")->required();
    add_common_options(*sub, a->options, opt::all, "json|csv|h5");
    add_threads_option(*sub, a->threads);
    sub->callback([a] { run_compare(*a); });
}

} // namespace drumbeat::analyzer::app
