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
    gather_to_root(m_comm, m_kept.events, events, nullptr, &m_counts);
    gather_to_root(m_comm, m_kept.ids, ids);
    m_kept.clear();
    if (m_rank != 0) {
        return;
    }
    const bool with_ids = ids.size() == events.size() && !ids.empty();
    merge_by_time();
    schema::EventBatch& batch = m_batch;
    batch.clear();
    for (std::size_t m = 0; m < m_order.size(); ++m) {
        batch.events.push_back(events[m_order[m]]);
        if (with_ids) {
            batch.ids.push_back(ids[m_order[m]]);
        }
        if (batch.size() >= m_batch_size || m + 1 == m_order.size()) {
            m_forwarded += batch.size();
            if (m_downstream != nullptr) {
                m_downstream->write_events(batch);
            }
            batch.clear();
        }
    }
}

// Each rank's events come in time order (its collector's batches are, as a run file's rows
// must be): a merge of the ranks' runs, the lower rank first at equal times, gives the order
// of a stable sort of the concatenation in rank order. A run out of order (not expected) is
// sorted so.
void MpiFunnelSink::merge_by_time() {
    const auto& events = m_all.events;
    m_order.clear();
    m_order.reserve(events.size());
    std::vector<std::size_t> at(m_counts.size() + 1, 0);
    for (std::size_t r = 0; r < m_counts.size(); ++r) {
        at[r + 1] = at[r] + static_cast<std::size_t>(m_counts[r]);
    }
    bool sorted = true;
    for (std::size_t r = 0; r < m_counts.size() && sorted; ++r) {
        for (std::size_t k = at[r] + 1; k < at[r + 1] && sorted; ++k) {
            sorted = !(events[k].time < events[k - 1].time);
        }
    }
    if (!sorted) {
        m_order.resize(events.size());
        std::iota(m_order.begin(), m_order.end(), std::size_t{0});
        std::stable_sort(m_order.begin(), m_order.end(), [&](std::size_t a, std::size_t b) {
            return events[a].time < events[b].time;
        });
        return;
    }
    std::vector<std::size_t> next(at.begin(), at.end() - 1); // each rank's head
    // A heap of the ranks' heads by (time, rank): the smallest on top.
    const auto later = [&](std::size_t a, std::size_t b) {
        const double ta = events[next[a]].time;
        const double tb = events[next[b]].time;
        return ta > tb || (ta == tb && a > b);
    };
    std::vector<std::size_t> heap;
    for (std::size_t r = 0; r < m_counts.size(); ++r) {
        if (next[r] < at[r + 1]) {
            heap.push_back(r);
        }
    }
    std::make_heap(heap.begin(), heap.end(), later);
    while (!heap.empty()) {
        std::pop_heap(heap.begin(), heap.end(), later);
        const std::size_t r = heap.back();
        m_order.push_back(next[r]++);
        if (next[r] < at[r + 1]) {
            std::push_heap(heap.begin(), heap.end(), later);
        } else {
            heap.pop_back();
        }
    }
}

void MpiFunnelSink::drain() {
    gather_events();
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
