#pragma once
/// @file import_run.hpp
/// `drumbeat-analyze import`: a collision log of another solver (CSV, docs/IMPORT.md) plus the
/// drum and species (a scene JSON, or --drum and --species), optionally with particle frames
/// (a second CSV), turned into a run file of docs/HDF5_LAYOUT.md. Everything is read and checked
/// before anything is written; the run file is written under a temporary name and renamed when
/// whole, with /meta imported_from naming its sources (schema/run_provenance.hpp).
#include "drumbeat/schema/event_batch.hpp"
#include "drumbeat/schema/frame.hpp"
#include "drumbeat/schema/run_meta.hpp"
#include "import_csv.hpp"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace drumbeat::analyzer::app {

struct ImportArgs {
    std::string events;               ///< collision CSV
    std::string frames;               ///< particle CSV ("" = none)
    std::string scene;                ///< scene JSON ("" = --drum and --species)
    std::string drum;                 ///< "D:L:RPM"
    std::vector<std::string> species; ///< "NAME:ROLE:DIAMETER:DENSITY", scene order
    std::vector<std::string> columns; ///< "FIELD=HEADER" renames
    std::string delimiter = "comma";
    std::optional<double> end_time;
    std::string out;
};

/// The run's meta from the scene or --drum/--species (no particles yet).
[[nodiscard]] schema::RunMeta import_meta(const ImportArgs& a);

/// The events of the collision table, sorted by time (stable).
[[nodiscard]] std::vector<schema::CollisionEvent> import_events(const CsvTable& t,
                                                                const schema::RunMeta& meta);

/// The frames of the particle table (one per distinct time, particles in ascending id order);
/// fills meta.particles.
[[nodiscard]] std::vector<schema::Frame> import_frames(const CsvTable& t, schema::RunMeta& meta);

} // namespace drumbeat::analyzer::app
