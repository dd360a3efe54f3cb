#pragma once
/// @file run_job.hpp
/// What `drumbeat-sim SCENE.json` does without --check: fill (or place) the particles, settle,
/// rotate for the duration while the events, frames and ledger go to the sinks, then print a
/// summary. Returns the process exit code (0 done, 3 stopped by the stability guard, 1 stopped
/// by a signal); bad input throws ConfigError/IoError (exit code 2 in main).
#include "drumbeat/schema/scene.hpp"
#include "drumbeat/sim/simulation.hpp"
#include "run_source.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace drumbeat::sim::app {

class RankGroup;

struct RunOptions {
    std::string scene_file;
    std::string out;                  ///< HDF5 run file; empty = none
    std::vector<std::string> streams; ///< stream endpoint specs
    bool progress = true;             ///< progress line on stderr
    /// s of wall time between progress lines when stderr is not a terminal (0: every frame)
    double progress_every = 60.0;
    /// spatial re-sort every N neighbour rebuilds (0 = off); the library's default
    unsigned sort_every = SimulationOptions{}.sort_every_rebuilds;
    /// OpenMP threads of the step; 0 = omp_get_max_threads(); the library's default
    int threads = SimulationOptions{}.threads;
    bool balance_by_time = false; ///< SimulationOptions::balance_by_time (--balance time)
    bool allow_remote = false;    ///< --allow-remote: a pub: stream may bind beyond loopback
    /// The processes of the run (rank_group.hpp); null: one process.
    RankGroup* ranks = nullptr;
    /// Where the run starts: a fill and settling (none), the same run on in its file
    /// (--resume: `source` is that file, `out` its path) or a new run from a saved state
    /// (--from). run_source.hpp made every check; run_job drops the checkpoint's arrays once
    /// the simulation holds its state.
    enum class Start : std::uint8_t { fill, resume, branch } start = Start::fill;
    RunSource* source = nullptr;
    bool threads_given = false; ///< --threads was given (a resume keeps the saved count)
};

int run_job(const RunOptions& options, const schema::Scene& scene);

} // namespace drumbeat::sim::app
