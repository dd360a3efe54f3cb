#pragma once
/// @file run_source.hpp
/// Where a run starts when it does not start from a fill: `--resume RUN.h5` (the same run, on
/// in its own file) or `--from RUN.h5 [--at T]` (a new run from a saved state). Every check is
/// made here, before anything is written: a refusal is a ConfigError (exit 2, one line) and
/// leaves the run file as it was.
#include "drumbeat/schema/checkpoint.hpp"
#include "drumbeat/schema/run_meta.hpp"
#include "drumbeat/schema/scene.hpp"

#include <optional>
#include <string>

namespace drumbeat::sim::app {

struct RunSource {
    std::string path;              ///< the run file
    schema::RunMeta meta;          ///< its /meta
    schema::Checkpoint checkpoint; ///< the state to start from
};

/// --resume: the file's latest checkpoint and the scene it ran (from /meta/scene), with
/// time.duration = `duration` when given. Refused: a file that does not open or is held by
/// another process, of another schema version, without a checkpoint, or whose scene no longer
/// loads. `by_rows` (a run on ranks): the arrays a restore reads at a rank's rows alone
/// (SimulationCheckpoint::read_by_rows) are left in the file for it (schema::Checkpoint::deferred).
RunSource open_resume(const std::string& path, std::optional<double> duration, schema::Scene& scene,
                      bool by_rows = false);

/// --from: the latest checkpoint at or before `at` (the latest without it). Refused, besides
/// what open_resume refuses: no checkpoint at or before `at`; a scene that changes what a saved
/// state fixes: the species (names, diameters, materials), the particle counts, the drum's
/// diameter and length, the materials, the stiffness, the gravity (ConfigError at the key).
RunSource open_branch(const std::string& path, std::optional<double> at, const schema::Scene& scene,
                      bool by_rows = false);

} // namespace drumbeat::sim::app
