#pragma once
/// @file mpi_funnel_sink.hpp
/// MpiFunnelSink: the one run of many ranks (MpiDomain) into one set of sinks on rank 0
/// (docs/MPI.md). Every rank's Simulation writes into its own funnel; rank 0's funnel forwards
/// to the real sinks (the HDF5 run file, the summary's watch), the others' to nothing.
///   write_events   kept on this rank until the next drain or frame (not collective)
///   drain          collective: every rank's kept events gathered to rank 0, merged by time
///                  and forwarded (Simulation::run calls it through the domain every
///                  kDrainSteps steps, so that what a rank keeps stays bounded)
///   write_frame    collective: every rank's kept events gathered to rank 0, ordered by time
///                  (stable: rank order within one time), forwarded in batches, then rank 0's
///                  frame (the state is the same on every rank: it holds every particle)
///   write_ledger   collective: the contact sums (elastic, drive work, dissipation, drum
///                  torque) summed over the ranks; the particle energies are rank 0's
///   flush          collective: every rank's kept events gathered to rank 0 and forwarded, then
///                  the downstream flush (before a checkpoint: its events are in the file)
///   end_run        collective: the last events gathered, then rank 0's end_run, whose event
///                  count includes them
/// The ranks call write_frame, write_ledger, flush and end_run at the same steps (the run loop is
/// the same on every rank).
#include "drumbeat/recorder/event_sink.hpp"

#include <cstddef>
#include <mpi.h>
#include <vector>

namespace drumbeat::sim {

class MpiFunnelSink final : public recorder::EventSink {
public:
    /// `downstream`: the sinks on rank 0 (ignored on the other ranks); not owned.
    MpiFunnelSink(MPI_Comm comm, recorder::EventSink* downstream, std::size_t batch_size = 4096);

    void begin_run(const schema::RunMeta& meta) override;
    void write_events(const schema::EventBatch& batch) override;
    void write_frame(const schema::Frame& frame) override;
    void write_ledger(const schema::LedgerRecord& row) override;
    void flush() override;
    void end_run(const recorder::RunStatus& status) override;

    /// Collective: the kept events gathered and forwarded now (without the downstream flush).
    void drain();
    /// Events this rank keeps for the next drain or frame.
    [[nodiscard]] std::size_t kept() const noexcept { return m_kept.events.size(); }
    /// Events forwarded to the downstream sinks so far (rank 0; 0 elsewhere).
    [[nodiscard]] std::uint64_t forwarded() const noexcept { return m_forwarded; }

private:
    /// Collective: every rank's kept events to rank 0, forwarded there in time order.
    void gather_events();
    /// m_order: m_all's events by time (m_counts: each rank's, in rank order).
    void merge_by_time();

    MPI_Comm m_comm;
    int m_rank = 0;
    int m_size = 1;
    recorder::EventSink* m_downstream;
    std::size_t m_batch_size;
    schema::EventBatch m_kept;
    schema::EventBatch m_all;         ///< gather_events(): every rank's, on rank 0
    std::vector<std::size_t> m_order; ///< gather_events(): m_all by time
    std::vector<int> m_counts;        ///< gather_events(): m_all's events of each rank
    schema::EventBatch m_batch;       ///< gather_events(): the batch forwarded
    bool m_with_ids = false;
    std::uint64_t m_forwarded = 0;
};

} // namespace drumbeat::sim
