#pragma once
/// @file ghost_exchange.hpp
/// GhostExchange: what the ranks of an MpiDomain send each other between two neighbour
/// rebuilds (docs/MPI.md "Communication").
///
/// A rank's arrays hold its list region's particles (MpiDomain), and between rebuilds it
/// advances only those it owns. Its ghosts are the particles owned by another rank that one of the
/// pairs it evaluates reaches. From the owner of each particle and the evaluating rank of each pair
/// of its own list (which holds every pair that reaches one of its particles: its slab and
/// halo, MpiDomain), every rank derives, for each other rank s and in particle index order:
///   from[s]  its ghosts that s owns (what it receives from s, and sends forces back for)
///   to[s]    its own particles that are ghosts on s (what it sends to s)
/// The lists are in id order, so they match whatever the two ranks' index orders: to[s] on rank
/// r is from[r] on rank s, element by element.
///
/// Per step:
///   forward  after the drift, x, v and ω of to[s] go to s (72 B a particle): the pair kernel
///            reads the partner's position, velocity and spin (its radius, mass and species
///            never change)
///   reverse  after the pair loop, the force and torque this rank added to from[s] go back to
///            s (48 B a particle), which adds them to its own; the ghosts' sums restart from
///            zero
/// Wherever the whole state is read:
///   gather   every rank's owned particles' x, v and ω, in id order, to every rank (tests:
///            MPI_Allgatherv, 72 N B received by each rank) or to rank 0 alone (frames, ledger
///            rows, checkpoints: MPI_Gatherv), into a buffer by id (72 N B on each receiving
///            rank): the receiver's ParticleState is left as it is
#include "drumbeat/sim/pair_ij.hpp"
#include "drumbeat/sim/particle_state.hpp"

#include <cstdint>
#include <mpi.h>
#include <span>
#include <vector>

namespace drumbeat::sim {

class GhostExchange {
public:
    explicit GhostExchange(MPI_Comm comm);

    /// The lists of a rebuilt neighbour list. owner_by_id: every particle's owner, by id;
    /// owner: by particle index (of this rank's arrays), the rank that owns it; id: by particle
    /// index, its id; evaluator: by pair, the rank that evaluates it.
    void build(std::span<const int> owner_by_id, std::span<const int> owner,
               std::span<const std::uint32_t> id, std::span<const PairIJ> pairs,
               std::span<const int> evaluator);
    /// The owners alone, by id, for gather() before the first build() (a restore that kept
    /// each rank's region: MpiDomain::restored); the ghost lists stay empty.
    void set_owners(std::span<const int> owner_by_id);
    /// Sends x, v, ω of this rank's boundary particles to the ranks that hold them as ghosts,
    /// and takes its ghosts' from their owners; `also`: a request of the caller's to complete
    /// in the same wait (or MPI_REQUEST_NULL).
    void forward(ParticleState& p, MPI_Request also);
    /// forward in two halves, and the reverse exchange (the force and torque on each ghost to
    /// its owner, which adds them to its own in rank order; the ghosts' sums restart from zero),
    /// which has only the two: post_* sends (the values are packed: the caller may
    /// go on changing them) and posts the receives; finish_* waits and applies what came.
    /// Between the two halves the caller works on what the messages neither carry nor change
    /// (the drift of particles not in sent(); the wall contacts of its own particles).
    void post_forward(const ParticleState& p);
    void finish_forward(ParticleState& p, MPI_Request also);
    void post_reverse(const ParticleState& p);
    void finish_reverse(ParticleState& p);
    /// This rank's particles that are ghosts on another rank (the union of the to lists), by
    /// index, ascending.
    [[nodiscard]] std::span<const std::uint32_t> sent() const noexcept { return m_sent; }
    /// Every rank's owned particles' x, v, ω (the owners of build()) into the buffer by id
    /// (gathered_x() …) of every rank, or of rank 0 alone (`everywhere` false); the other ranks'
    /// buffers are emptied. Reads only this rank's own rows of `p`. Before the first build()
    /// (every rank holds and advances every particle) the buffer is `p`'s rows by id, with no
    /// message.
    void gather(const ParticleState& p, bool everywhere);
    /// By id (index = id, all N): x (m), v (m/s), ω (rad/s) of every particle as of the last
    /// gather() that reached this rank; empty on a rank it did not reach.
    [[nodiscard]] std::span<const Vec3> gathered_x() const noexcept { return m_gathered_x; }
    [[nodiscard]] std::span<const Vec3> gathered_v() const noexcept { return m_gathered_v; }
    [[nodiscard]] std::span<const Vec3> gathered_w() const noexcept { return m_gathered_w; }
    /// The buffer by id emptied and released (a restore: the state it held is not the run's).
    void clear_gathered() noexcept {
        std::vector<Vec3>().swap(m_gathered_x);
        std::vector<Vec3>().swap(m_gathered_v);
        std::vector<Vec3>().swap(m_gathered_w);
    }

    /// Ghosts of this rank (particles).
    [[nodiscard]] std::size_t ghosts() const noexcept { return m_ghosts; }
    /// mask[i] = 1 for each ghost i of this rank (by particle index).
    void mark_ghosts(std::span<std::uint8_t> mask) const {
        for (const auto& from : m_from) {
            for (const std::uint32_t g : from) {
                mask[g] = 1;
            }
        }
    }
    /// B this rank sent since construction.
    [[nodiscard]] std::uint64_t bytes_sent() const noexcept { return m_bytes_sent; }
    /// For tests: drop the forward message of one ghost (its owner's new state never arrives),
    /// or the reverse one (its force never reaches the owner).
    void set_drop_forward(bool on) noexcept { m_drop_forward = on; }
    void set_drop_reverse(bool on) noexcept { m_drop_reverse = on; }

private:
    /// m_counts and m_displs of gather() from m_owner.
    void count_owned();
    /// Posts the receives and sends of one exchange of `width` doubles a particle, packed by
    /// `pack(index, out)` from the `send` lists; wait() completes them (and `also`), the
    /// received values by rank then in m_in[s].
    template <class Pack>
    void post(const std::vector<std::vector<std::uint32_t>>& send,
              const std::vector<std::vector<std::uint32_t>>& receive, std::size_t width, Pack pack);
    void wait(MPI_Request also);

    MPI_Comm m_comm;
    int m_rank = 0;
    int m_size = 1;
    std::vector<int> m_owner;                       ///< by id, as of build()
    std::vector<std::uint32_t> m_index;             ///< gather: by id, the particle's index
    std::vector<std::vector<std::uint32_t>> m_to;   ///< by rank: own particles it needs
    std::vector<std::vector<std::uint32_t>> m_from; ///< by rank: its particles this rank needs
    std::vector<std::uint32_t> m_sent;              ///< the union of m_to, ascending
    std::vector<std::vector<double>> m_out, m_in;   ///< by rank: message buffers
    std::vector<MPI_Request> m_requests;
    std::vector<int> m_counts, m_displs;                        ///< gather: doubles by rank
    std::vector<double> m_mine, m_all;                          ///< gather buffers
    std::vector<Vec3> m_gathered_x, m_gathered_v, m_gathered_w; ///< gather: by id
    std::size_t m_ghosts = 0;
    std::uint64_t m_bytes_sent = 0;
    bool m_drop_forward = false;
    bool m_drop_reverse = false;
};

} // namespace drumbeat::sim
