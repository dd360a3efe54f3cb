#include "drumbeat/sim/ghost_exchange.hpp"

#include "vec3_pack.hpp"

#include <algorithm>

namespace drumbeat::sim {

namespace {
constexpr int kTag = 0x6768; // the ghost messages (forward and reverse; each completes in turn)
constexpr std::size_t kForce = 6;              // f, t
constexpr std::size_t kState = kParticleState; // x, v, ω
// Each message in pieces of at most this many bytes: under Open MPI's shared-memory eager limit
// (4 KiB with its header), so a piece is copied into the receiver's queue as it is sent and
// the receiver needs no handshake with the sender; one message of 10-16 kB (the ghosts of
// paper-F10-n40) went by rendezvous and cost twice the time (tools/bench/mpi_exchange_bench.cpp,
// docs/PERFORMANCE.md "Fewer waits per step").
constexpr std::size_t kPieceBytes = 3968;
} // namespace

GhostExchange::GhostExchange(MPI_Comm comm) : m_comm(comm) {
    MPI_Comm_rank(comm, &m_rank);
    MPI_Comm_size(comm, &m_size);
    const auto r = static_cast<std::size_t>(m_size);
    m_to.resize(r);
    m_from.resize(r);
    m_out.resize(r);
    m_in.resize(r);
    m_counts.assign(r, 0);
    m_displs.assign(r, 0);
}

void GhostExchange::build(std::span<const int> owner_by_id, std::span<const int> owner,
                          std::span<const std::uint32_t> id, std::span<const PairIJ> pairs,
                          std::span<const int> evaluator) {
    const std::size_t n = owner.size();
    m_owner.assign(owner_by_id.begin(), owner_by_id.end());
    for (auto& l : m_to) {
        l.clear();
    }
    for (auto& l : m_from) {
        l.clear();
    }
    std::vector<std::uint8_t> ghost(n, 0);
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        const int e = evaluator[k];
        for (const std::uint32_t q : {pairs[k].i, pairs[k].j}) {
            if (e == m_rank) {
                ghost[q] |= owner[q] != m_rank ? 1 : 0;
            } else if (owner[q] == m_rank) {
                m_to[static_cast<std::size_t>(e)].push_back(q);
            }
        }
    }
    m_ghosts = 0;
    for (std::size_t q = 0; q < n; ++q) {
        if (ghost[q] != 0) {
            m_from[static_cast<std::size_t>(owner[q])].push_back(static_cast<std::uint32_t>(q));
            ++m_ghosts;
        }
    }
    // In id order: the two ranks of a message may hold the particles in different index orders.
    const auto by_id = [&](std::uint32_t a, std::uint32_t b) { return id[a] < id[b]; };
    for (auto& l : m_to) {
        std::sort(l.begin(), l.end(), by_id);
        l.erase(std::unique(l.begin(), l.end()), l.end());
    }
    for (auto& l : m_from) {
        std::sort(l.begin(), l.end(), by_id);
    }
    m_sent.clear();
    for (const auto& l : m_to) {
        m_sent.insert(m_sent.end(), l.begin(), l.end());
    }
    std::sort(m_sent.begin(), m_sent.end());
    m_sent.erase(std::unique(m_sent.begin(), m_sent.end()), m_sent.end());
    count_owned();
}

void GhostExchange::set_owners(std::span<const int> owner_by_id) {
    m_owner.assign(owner_by_id.begin(), owner_by_id.end());
    count_owned();
}

void GhostExchange::count_owned() {
    std::fill(m_counts.begin(), m_counts.end(), 0);
    for (const int o : m_owner) {
        m_counts[static_cast<std::size_t>(o)] += static_cast<int>(kState);
    }
    for (std::size_t s = 1; s < m_counts.size(); ++s) {
        m_displs[s] = m_displs[s - 1] + m_counts[s - 1];
    }
}

namespace {
/// A message of `total` doubles (`width` a particle) in pieces of whole particles of at most
/// kPieceBytes (0: one piece), in order: `f(first double, count)`. The pieces of one message
/// share its tag and arrive in order (MPI's non-overtaking rule).
template <class F>
void for_each_piece(std::size_t total, std::size_t width, F f) {
    const std::size_t piece =
        kPieceBytes == 0 ? total : std::max<std::size_t>(1, kPieceBytes / (8 * width)) * width;
    for (std::size_t at = 0; at < total; at += piece) {
        f(at, std::min(piece, total - at));
    }
}
} // namespace

template <class Pack>
void GhostExchange::post(const std::vector<std::vector<std::uint32_t>>& send,
                         const std::vector<std::vector<std::uint32_t>>& receive, std::size_t width,
                         Pack pack) {
    m_requests.clear();
    for (int s = 0; s < m_size; ++s) {
        const auto us = static_cast<std::size_t>(s);
        if (s == m_rank || receive[us].empty()) {
            continue;
        }
        m_in[us].resize(width * receive[us].size());
        for_each_piece(m_in[us].size(), width, [&](std::size_t at, std::size_t count) {
            m_requests.emplace_back();
            MPI_Irecv(m_in[us].data() + at, static_cast<int>(count), MPI_DOUBLE, s, kTag, m_comm,
                      &m_requests.back());
        });
    }
    for (int s = 0; s < m_size; ++s) {
        const auto us = static_cast<std::size_t>(s);
        if (s == m_rank || send[us].empty()) {
            continue;
        }
        std::vector<double>& out = m_out[us];
        out.resize(width * send[us].size());
        for (std::size_t m = 0; m < send[us].size(); ++m) {
            pack(send[us][m], out.data() + width * m);
        }
        for_each_piece(out.size(), width, [&](std::size_t at, std::size_t count) {
            m_requests.emplace_back();
            MPI_Isend(out.data() + at, static_cast<int>(count), MPI_DOUBLE, s, kTag, m_comm,
                      &m_requests.back());
        });
        m_bytes_sent += 8ULL * out.size();
    }
}

void GhostExchange::wait(MPI_Request also) {
    m_requests.push_back(also);
    MPI_Waitall(static_cast<int>(m_requests.size()), m_requests.data(), MPI_STATUSES_IGNORE);
    m_requests.clear();
}

void GhostExchange::post_forward(const ParticleState& p) {
    post(m_to, m_from, kState, [&](std::uint32_t i, double* out) { put_state(out, p, i); });
}

void GhostExchange::finish_forward(ParticleState& p, MPI_Request also) {
    wait(also);
    bool dropped = !m_drop_forward;
    for (std::size_t s = 0; s < m_from.size(); ++s) {
        const auto& from = m_from[s];
        for (std::size_t m = dropped ? 0 : 1; m < from.size(); ++m) {
            get_state(m_in[s].data() + kState * m, p, from[m]);
        }
        dropped = dropped || !from.empty();
    }
}

void GhostExchange::forward(ParticleState& p, MPI_Request also) {
    post_forward(p);
    finish_forward(p, also);
}

void GhostExchange::post_reverse(const ParticleState& p) {
    post(m_from, m_to, kForce, [&](std::uint32_t i, double* out) {
        put_vec3(out, p.f[i]);
        put_vec3(out + 3, p.t[i]);
    });
}

void GhostExchange::finish_reverse(ParticleState& p) {
    wait(MPI_REQUEST_NULL);
    bool dropped = !m_drop_reverse;
    for (std::size_t s = 0; s < m_to.size(); ++s) { // rank order: reproducible sums
        const auto& to = m_to[s];
        for (std::size_t m = dropped ? 0 : 1; m < to.size(); ++m) {
            const double* in = m_in[s].data() + kForce * m;
            p.f[to[m]] += get_vec3(in);
            p.t[to[m]] += get_vec3(in + 3);
        }
        dropped = dropped || !to.empty();
    }
    const Vec3 zero = Vec3::Zero();
    for (const auto& from : m_from) {
        for (const std::uint32_t g : from) {
            p.f[g] = zero;
            p.t[g] = zero;
        }
    }
}

// Each owner's particles in id order (both sides know the owners by id; no id travels), unpacked
// by id into the buffer of each receiving rank (its own particles too: the same bits).
void GhostExchange::gather(const ParticleState& p, bool everywhere) {
    const bool receives = everywhere || m_rank == 0;
    const std::size_t n = m_owner.size(); // the run's particle count, by id
    if (!receives) {
        m_gathered_x.clear();
        m_gathered_v.clear();
        m_gathered_w.clear();
    }
    if (n == 0) { // no list built yet: every rank holds every particle, current
        if (receives) {
            m_gathered_x.resize(p.size());
            m_gathered_v.resize(p.size());
            m_gathered_w.resize(p.size());
            for (std::size_t i = 0; i < p.size(); ++i) {
                m_gathered_x[p.id[i]] = p.x[i];
                m_gathered_v[p.id[i]] = p.v[i];
                m_gathered_w[p.id[i]] = p.w[i];
            }
        }
        return;
    }
    m_index.resize(n);
    for (std::size_t i = 0; i < p.size(); ++i) {
        m_index[p.id[i]] = static_cast<std::uint32_t>(i);
    }
    m_mine.clear();
    for (std::size_t id = 0; id < n; ++id) {
        if (m_owner[id] == m_rank) {
            const std::uint32_t i = m_index[id];
            const std::size_t at = m_mine.size();
            m_mine.resize(at + kState);
            put_state(m_mine.data() + at, p, i);
        }
    }
    m_all.resize(receives ? static_cast<std::size_t>(m_displs.back() + m_counts.back()) : 0);
    if (everywhere) {
        MPI_Allgatherv(m_mine.data(), static_cast<int>(m_mine.size()), MPI_DOUBLE, m_all.data(),
                       m_counts.data(), m_displs.data(), MPI_DOUBLE, m_comm);
        m_bytes_sent += 8ULL * m_mine.size() * static_cast<std::uint64_t>(m_size - 1);
    } else {
        MPI_Gatherv(m_mine.data(), static_cast<int>(m_mine.size()), MPI_DOUBLE, m_all.data(),
                    m_counts.data(), m_displs.data(), MPI_DOUBLE, 0, m_comm);
        m_bytes_sent += m_rank != 0 ? 8ULL * m_mine.size() : 0;
    }
    if (!receives) {
        return;
    }
    m_gathered_x.resize(n);
    m_gathered_v.resize(n);
    m_gathered_w.resize(n);
    std::vector<std::size_t> at(m_displs.begin(), m_displs.end());
    for (std::size_t id = 0; id < n; ++id) {
        const auto s = static_cast<std::size_t>(m_owner[id]);
        const double* in = m_all.data() + at[s];
        m_gathered_x[id] = get_vec3(in);
        m_gathered_v[id] = get_vec3(in + 3);
        m_gathered_w[id] = get_vec3(in + 6);
        at[s] += kState;
    }
    // The receive buffer is as large as the state (72 N B): not kept between gathers (frames
    // and checkpoints are far apart; a rank's peak is at a checkpoint's capture).
    std::vector<double>().swap(m_all);
}

} // namespace drumbeat::sim
