// RankGroup in a build with MPI: MPI_Init only under a launcher, so that a plain
// `drumbeat-sim` run stays the single-process one (no MPI runtime started).
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/mpi_domain.hpp"
#include "drumbeat/sim/mpi_funnel_sink.hpp"
#include "rank_group.hpp"

#include <cstdlib>
#include <fmt/format.h>
#include <mpi.h>
#include <string>
#include <vector>

namespace drumbeat::sim::app {

namespace {
/// Whether an MPI launcher started this process (OpenMPI, MPICH/Hydra, PMIx, SLURM's PMI).
bool launched_by_mpi() {
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"}) {
        if (std::getenv(name) != nullptr) {
            return true;
        }
    }
    return false;
}
} // namespace

struct RankGroup::Impl {
    bool initialised = false;
    int rank = 0;
    int size = 1;
    int thread_level = MPI_THREAD_SINGLE; ///< what MPI_Init_thread provided
    std::unique_ptr<MpiDomain> domain;
    std::unique_ptr<MpiFunnelSink> funnel;
};

RankGroup::RankGroup() : m(std::make_unique<Impl>()) {}

RankGroup::RankGroup(int& argc, char**& argv) : m(std::make_unique<Impl>()) {
    if (!launched_by_mpi()) {
        return;
    }
    // Threads inside a rank: the hooks' messages are sent by the thread that runs the step,
    // some from inside its parallel regions (MpiDomain::post_ghosts) while the others wait.
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &m->thread_level);
    m->initialised = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &m->rank);
    MPI_Comm_size(MPI_COMM_WORLD, &m->size);
}

RankGroup::~RankGroup() {
    if (m->initialised) {
        m->funnel.reset();
        m->domain.reset();
        MPI_Finalize();
    }
}

int RankGroup::rank() const noexcept {
    return m->rank;
}
int RankGroup::size() const noexcept {
    return m->size;
}

recorder::EventSink& RankGroup::attach(Simulation& sim, recorder::EventSink& downstream,
                                       const std::atomic<bool>& local_stop,
                                       const schema::DecompositionSpec& decomposition) {
    if (m->size <= 1) {
        return downstream;
    }
    if (sim.threads() > 1 && m->thread_level < MPI_THREAD_FUNNELED) {
        throw ConfigError("--threads", fmt::format("this MPI library runs one thread a process "
                                                   "(MPI_THREAD_FUNNELED not provided): give "
                                                   "--threads 1, or one rank per core"));
    }
    m->domain = std::make_unique<MpiDomain>(MPI_COMM_WORLD, &local_stop);
    m->domain->set_balance(decomposition.balance);
    m->domain->set_tolerance(decomposition.tolerance);
    // Test hook: DRUMBEAT_TEST_CHECKPOINT_DROP_RANK=R leaves rank R's pair records out of the
    // checkpoints (tests/scripts/checkpoint_mpi.sh: the resume must then differ).
    if (const char* r = std::getenv("DRUMBEAT_TEST_CHECKPOINT_DROP_RANK"); r != nullptr && *r) {
        m->domain->set_drop_collected_pairs(std::atoi(r));
    }
    // DRUMBEAT_MPI_TIMES=1: the summary adds where each rank's step time went (report()).
    if (const char* t = std::getenv("DRUMBEAT_MPI_TIMES"); t != nullptr && *t && *t != '0') {
        m->domain->set_timed(true);
    }
    m->funnel = std::make_unique<MpiFunnelSink>(MPI_COMM_WORLD, &downstream);
    m->domain->set_event_drain([funnel = m->funnel.get()] { funnel->drain(); });
    sim.set_domain(m->domain.get());
    sim.set_stop_flag(&m->domain->stop_flag());
    return *m->funnel;
}

const std::atomic<bool>& RankGroup::stop_flag(const std::atomic<bool>& local_stop) const {
    return m->domain ? m->domain->stop_flag() : local_stop;
}

void RankGroup::barrier() const {
    if (m->initialised) {
        MPI_Barrier(MPI_COMM_WORLD);
    }
}

std::uint64_t RankGroup::sum(std::uint64_t mine) const {
    sum(std::span<std::uint64_t>(&mine, 1));
    return mine;
}

void RankGroup::sum(std::span<std::uint64_t> values) const {
    if (m->initialised && m->size > 1 && !values.empty()) {
        MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_UINT64_T,
                      MPI_SUM, MPI_COMM_WORLD);
    }
}

int RankGroup::max(int mine) const {
    if (m->initialised && m->size > 1) {
        MPI_Allreduce(MPI_IN_PLACE, &mine, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    }
    return mine;
}

std::string RankGroup::report() const {
    if (!m->domain) {
        return {};
    }
    const MpiDomainStats& s = m->domain->stats();
    std::uint64_t local[5] = {s.bytes_sent, s.ghost_particles, s.owned_particles, s.migrations,
                              s.rebuild_bytes};
    std::uint64_t total[5] = {};
    MPI_Reduce(local, total, 5, MPI_UINT64_T, MPI_SUM, 0, MPI_COMM_WORLD);
    const double exchanges = static_cast<double>(std::max<std::uint64_t>(s.exchanges, 1));
    const double owned = static_cast<double>(std::max<std::uint64_t>(total[2], 1));
    std::string times;
    if (DomainTimes* mine = m->domain->times(); mine != nullptr) {
        const std::size_t k = mine->seconds.size();
        std::vector<double> all(k * static_cast<std::size_t>(m->size));
        MPI_Gather(mine->seconds.data(), static_cast<int>(k), MPI_DOUBLE, all.data(),
                   static_cast<int>(k), MPI_DOUBLE, 0, MPI_COMM_WORLD);
        // What each rank evaluated, per force sample (the work of its slab, counted)
        const std::uint64_t work[4] = {s.particle_samples, s.candidate_samples, s.touching_samples,
                                       s.wall_samples};
        std::vector<std::uint64_t> works(4 * static_cast<std::size_t>(m->size));
        MPI_Gather(work, 4, MPI_UINT64_T, works.data(), 4, MPI_UINT64_T, 0, MPI_COMM_WORLD);
        for (int r = 0; r < m->size; ++r) {
            times += fmt::format("\ntimes      rank {} (s):", r);
            for (std::size_t c = 0; c < k; ++c) {
                times += fmt::format(" {} {:.3f}", kDomainPhaseNames[c],
                                     all[static_cast<std::size_t>(r) * k + c]);
            }
            const std::uint64_t* w = works.data() + 4 * static_cast<std::size_t>(r);
            times += fmt::format(
                "\nwork       rank {} per force sample: particles {:.1f} "
                "candidate pairs {:.1f} touching pairs {:.1f} wall contacts "
                "{:.1f}",
                r, static_cast<double>(w[0]) / exchanges, static_cast<double>(w[1]) / exchanges,
                static_cast<double>(w[2]) / exchanges, static_cast<double>(w[3]) / exchanges);
        }
    }
    return fmt::format(
               "ranks      {} axial slabs: {:.3g} B sent per force sample (all ranks), "
               "ghost fraction {:.3g} (particles a rank's pairs reach beyond its slab, "
               "per owned particle), {} owner changes in {} rebuilds (new faces at {}; {:.3g} B "
               "sent per rebuild and rank)",
               m->size, static_cast<double>(total[0]) / exchanges,
               static_cast<double>(total[1]) / owned, total[3], s.rebuilds, s.cuts,
               static_cast<double>(total[4]) /
                   static_cast<double>(std::max<std::uint64_t>(s.rebuilds, 1) *
                                       static_cast<std::uint64_t>(m->size))) +
           times;
}

} // namespace drumbeat::sim::app
