#include "drumbeat/sim/mpi_funnel_sink.hpp"

#include "mpi_gather.hpp"

#include <algorithm>
#include <numeric>
#include <vector>

namespace drumbeat::sim {

MpiFunnelSink::MpiFunnelSink(MPI_Comm comm, recorder::EventSink* downstream, std::size_t batch_size)
    : m_comm(comm), m_downstream(downstream), m_batch_size(std::max<std::size_t>(batch_size, 1)) {
    MPI_Comm_rank(comm, &m_rank);
    MPI_Comm_size(comm, &m_size);
    if (m_rank != 0) {
        m_downstream = nullptr;
    }
}

void MpiFunnelSink::begin_run(const schema::RunMeta& meta) {
    if (m_downstream != nullptr) {
        m_downstream->begin_run(meta);
    }
}

void MpiFunnelSink::write_events(const schema::EventBatch& batch) {
    m_with_ids = m_with_ids || batch.has_ids();
    m_kept.events.insert(m_kept.events.end(), batch.events.begin(), batch.events.end());
    m_kept.ids.insert(m_kept.ids.end(), batch.ids.begin(), batch.ids.end());
}

void MpiFunnelSink::gather_events() {
    // (the buffers are members: their memory is kept from one frame to the next)
    auto& events = m_all.events;
    auto& ids = m_all.ids;
    gather_to_root(m_comm, m_kept.events, events);
    gather_to_root(m_comm, m_kept.ids, ids);
    m_kept.clear();
    if (m_rank != 0) {
        return;
    }
    const bool with_ids = ids.size() == events.size() && !ids.empty();
    std::vector<std::size_t>& order = m_order;
    order.resize(events.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return events[a].time < events[b].time; });
    schema::EventBatch& batch = m_batch;
    batch.clear();
    for (std::size_t m = 0; m < order.size(); ++m) {
        batch.events.push_back(events[order[m]]);
        if (with_ids) {
            batch.ids.push_back(ids[order[m]]);
        }
        if (batch.size() >= m_batch_size || m + 1 == order.size()) {
            m_forwarded += batch.size();
            if (m_downstream != nullptr) {
                m_downstream->write_events(batch);
            }
            batch.clear();
        }
    }
}

void MpiFunnelSink::write_frame(const schema::Frame& frame) {
    gather_events();
    if (m_downstream != nullptr) {
        m_downstream->write_frame(frame);
    }
}

void MpiFunnelSink::write_ledger(const schema::LedgerRecord& row) {
    double sums[6] = {row.elastic,
                      row.drive_work,
                      row.dissipated_normal,
                      row.dissipated_tangential,
                      row.dissipated_rolling,
                      row.drum_torque};
    if (m_rank == 0) {
        MPI_Reduce(MPI_IN_PLACE, sums, 6, MPI_DOUBLE, MPI_SUM, 0, m_comm);
    } else {
        MPI_Reduce(sums, nullptr, 6, MPI_DOUBLE, MPI_SUM, 0, m_comm);
    }
    if (m_downstream == nullptr) {
        return;
    }
    schema::LedgerRecord total = row;
    total.elastic = sums[0];
    total.drive_work = sums[1];
    total.dissipated_normal = sums[2];
    total.dissipated_tangential = sums[3];
    total.dissipated_rolling = sums[4];
    total.drum_torque = sums[5];
    m_downstream->write_ledger(total);
}

void MpiFunnelSink::flush() {
    gather_events();
    if (m_downstream != nullptr) {
        m_downstream->flush();
    }
}

void MpiFunnelSink::end_run(const recorder::RunStatus& status) {
    const std::uint64_t before = m_forwarded;
    gather_events();
    if (m_downstream != nullptr) {
        recorder::RunStatus total = status;
        total.events += m_forwarded - before;
        m_downstream->end_run(total);
    }
}

} // namespace drumbeat::sim
