#pragma once
/// @file rank_group.hpp
/// RankGroup: the processes of one drumbeat-sim run (docs/MPI.md). Started by an MPI launcher
/// (mpirun, srun) in a build with MPI, the run's work is divided among them (MpiDomain) and
/// its output funnelled to rank 0 (MpiFunnelSink); otherwise (no launcher, or a build without
/// MPI) it is the one process of today, and nothing here touches the step.
#include "drumbeat/recorder/event_sink.hpp"
#include "drumbeat/sim/simulation.hpp"

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace drumbeat::sim::app {

class RankGroup {
public:
    RankGroup(); ///< one process
    /// MPI_Init when started by an MPI launcher (and the build has MPI).
    RankGroup(int& argc, char**& argv);
    RankGroup(const RankGroup&) = delete;
    RankGroup& operator=(const RankGroup&) = delete;
    ~RankGroup(); ///< MPI_Finalize

    [[nodiscard]] int rank() const noexcept;
    [[nodiscard]] int size() const noexcept;
    [[nodiscard]] bool root() const noexcept { return rank() == 0; }

    /// With more than one rank: divides sim's work among the ranks (slabs cut as the scene's
    /// `decomposition` says) and shares the stop request `local_stop`; returns
    /// the sink sim writes to (a funnel into `downstream` on rank 0). With one: returns
    /// `downstream`.
    recorder::EventSink& attach(Simulation& sim, recorder::EventSink& downstream,
                                const std::atomic<bool>& local_stop,
                                const schema::DecompositionSpec& decomposition = {});
    /// The stop request every rank agrees on (after attach), else `local_stop`.
    [[nodiscard]] const std::atomic<bool>& stop_flag(const std::atomic<bool>& local_stop) const;
    /// Waits for every rank (nothing with one).
    void barrier() const;
    /// Collective: `mine` summed over the ranks, on every rank (`mine` with one). For the run's
    /// event count (each rank counts the events of its own contacts; after a resume rank 0 also
    /// holds the checkpoint's count, the others start from zero) and its open contacts.
    [[nodiscard]] std::uint64_t sum(std::uint64_t mine) const;
    /// The same for several values in one collective: each replaced by its sum.
    void sum(std::span<std::uint64_t> values) const;
    /// Collective: the largest `mine` of the ranks, on every rank (`mine` with one). For the
    /// signal that stopped the run, which may have reached one rank alone.
    [[nodiscard]] int max(int mine) const;
    /// One line on the decomposition (empty with one rank).
    [[nodiscard]] std::string report() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m;
};

} // namespace drumbeat::sim::app
