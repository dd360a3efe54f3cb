/// drumbeat-analyze import: a run file from another solver's collision log (docs/IMPORT.md).
#include "analyze_options.hpp"
#include "commands.hpp"
#include "drumbeat/analyzer/output_file.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "drumbeat/schema/run_provenance.hpp"
#include "import_run.hpp"

#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>

namespace drumbeat::analyzer::app {

namespace {

const std::vector<std::string> kFields{"time",
                                       "x",
                                       "y",
                                       "z",
                                       "pair",
                                       "species1",
                                       "species2",
                                       "energy",
                                       "energy_normal",
                                       "energy_tangential",
                                       "energy_rolling",
                                       "impact_speed",
                                       "kind",
                                       "id",
                                       "species",
                                       "vx",
                                       "vy",
                                       "vz",
                                       "radius"};

std::map<std::string, std::string> renames(const std::vector<std::string>& columns) {
    std::map<std::string, std::string> out;
    for (const auto& c : columns) {
        const auto eq = c.find('=');
        const auto field = c.substr(0, eq);
        if (eq == std::string::npos || eq + 1 == c.size() ||
            std::find(kFields.begin(), kFields.end(), field) == kFields.end()) {
            throw ConfigError("--column", fmt::format("bad rename '{}'; allowed: FIELD=HEADER with "
                                                      "FIELD one of {}",
                                                      c, fmt::join(kFields, ", ")));
        }
        out[field] = c.substr(eq + 1);
    }
    return out;
}

/// 64-bit FNV-1a of a file's bytes (the run id of an import: the same inputs, the same id).
std::uint64_t fnv1a(const std::string& path, std::uint64_t h) {
    std::ifstream in(path, std::ios::binary);
    char buf[65536];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
        for (std::streamsize k = 0; k < in.gcount(); ++k) {
            h = (h ^ static_cast<unsigned char>(buf[k])) * 0x100000001b3ull;
        }
    }
    return h;
}

void note_unused(const CsvTable& t) {
    const auto unused = t.unused();
    if (!unused.empty()) {
        std::cerr << fmt::format("drumbeat-analyze: note: {}: columns not imported: {}\n", t.name(),
                                 fmt::join(unused, ", "));
    }
}

void run_import(const ImportArgs& a) {
    if (a.out.empty()) {
        throw ConfigError("--out", "import needs --out RUN.h5");
    }
    const auto delimiter = parse_delimiter(a.delimiter);
    const auto names = renames(a.columns);
    auto meta = import_meta(a);
    // Everything is read and checked before anything is written.
    const auto events_table = CsvTable::read(a.events, delimiter, names);
    const auto events = import_events(events_table, meta);
    note_unused(events_table);
    std::vector<schema::Frame> frames;
    if (!a.frames.empty()) {
        const auto frames_table = CsvTable::read(a.frames, delimiter, names);
        frames = import_frames(frames_table, meta);
        note_unused(frames_table);
        if (frames.size() > 1 && a.scene.empty()) {
            meta.frame_interval = frames[1].time - frames[0].time;
        }
    }
    double latest = events.empty() ? 0.0 : events.back().time;
    if (!frames.empty()) {
        latest = std::max(latest, frames.back().time);
    }
    // The run's span is [start, end): by default just past the latest time, so that the whole
    // run holds every imported event and frame.
    const double end =
        a.end_time.value_or(std::nextafter(latest, std::numeric_limits<double>::infinity()));
    if (!std::isfinite(end) || end < latest) {
        throw ConfigError("--end-time", fmt::format("{} s; allowed: a time >= {} s, the latest "
                                                    "time in the files",
                                                    end, latest));
    }
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (const auto* p : {&a.events, &a.frames, &a.scene}) {
        h = p->empty() ? h : fnv1a(*p, h);
    }
    meta.run_id = fmt::format("import-{:016x}", h);
    OutputFile out(a.out);
    {
        auto writer = schema::RunFileWriter::create(out.temp_path(), meta);
        constexpr std::size_t kRows = 65536;
        std::size_t next = 0; // events already written
        schema::LedgerRecord ledger{};
        const double nan = std::numeric_limits<double>::quiet_NaN();
        const auto write_events_until = [&](double t, bool inclusive) {
            schema::EventBatch batch;
            while (next < events.size() &&
                   (events[next].time < t || (inclusive && events[next].time == t))) {
                const auto& e = events[next++];
                ledger.dissipated_normal += e.energy_normal;
                ledger.dissipated_tangential += e.energy_tangential;
                ledger.dissipated_rolling += e.energy_rolling;
                batch.events.push_back(e);
                if (batch.events.size() == kRows) {
                    writer.append_events(batch);
                    batch.events.clear();
                }
            }
            if (!batch.events.empty()) {
                writer.append_events(batch);
            }
        };
        for (const auto& f : frames) {
            write_events_until(f.time, true);
            writer.append_frame(f);
            // Only the dissipated columns are known: the imported energies up to the frame.
            ledger.time = f.time;
            ledger.kinetic = ledger.rotational = ledger.gravitational = ledger.elastic = nan;
            ledger.drive_work = ledger.drum_torque = nan;
            writer.append_ledger(ledger);
        }
        write_events_until(std::numeric_limits<double>::infinity(), true);
        writer.close(end);
    }
    const nlohmann::json provenance{
        {"tool", "drumbeat-analyze import"},
        {"events", a.events},
        {"frames", a.frames.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.frames)},
        {"scene", a.scene.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.scene)},
        {"columns", a.columns}};
    schema::write_import_provenance(out.temp_path(), provenance.dump());
    out.commit();
    emit(nlohmann::json{{"out", a.out},
                        {"run_id", meta.run_id},
                        {"events", events.size()},
                        {"frames", frames.size()},
                        {"particles", meta.particles.size()},
                        {"end_time", end}},
         std::string());
}

} // namespace

void add_import_command(CLI::App& app) {
    auto a = std::make_shared<ImportArgs>();
    auto* sub = app.add_subcommand("import", "a run file from another solver's collision log "
                                             "(CSV) and particle frames (docs/IMPORT.md)");
    sub->add_option("events", a->events,
                    "collision CSV: time, x, y, z, pair (or species1, "
                    "species2), energy (or energy_normal, ...)")
        ->required();
    sub->add_option("--frames", a->frames,
                    "particle CSV: time, id, species, x, y, z [vx vy vz "
                    "radius]");
    sub->add_option("--scene", a->scene, "scene JSON (drum, species; docs/SCENE_FORMAT.md)");
    sub->add_option("--drum", a->drum, "instead of --scene: D:L:RPM (m, m, rev/min)");
    sub->add_option("--species", a->species,
                    "instead of --scene: NAME:ROLE:DIAMETER:DENSITY (repeat, in order)");
    sub->add_option("--column", a->columns,
                    "FIELD=HEADER: the CSV column HEADER holds FIELD "
                    "(repeatable)");
    sub->add_option("--delimiter", a->delimiter, "comma (default), semicolon or blanks");
    sub->add_option("--end-time", a->end_time,
                    "end of the run, s (default: just past the "
                    "latest time in the files)");
    sub->add_option("--out", a->out, "run file to write (HDF5)")->required();
    sub->callback([a] { run_import(*a); });
}

} // namespace drumbeat::analyzer::app
