// RankGroup in a build without MPI: always one process.
#include "rank_group.hpp"

namespace drumbeat::sim::app {

struct RankGroup::Impl {};

RankGroup::RankGroup() = default;
RankGroup::RankGroup(int&, char**&) {}
RankGroup::~RankGroup() = default;
int RankGroup::rank() const noexcept {
    return 0;
}
int RankGroup::size() const noexcept {
    return 1;
}

recorder::EventSink& RankGroup::attach(Simulation&, recorder::EventSink& downstream,
                                       const std::atomic<bool>&, const schema::DecompositionSpec&) {
    return downstream;
}

const std::atomic<bool>& RankGroup::stop_flag(const std::atomic<bool>& local_stop) const {
    return local_stop;
}

void RankGroup::barrier() const {}

std::uint64_t RankGroup::sum(std::uint64_t mine) const {
    return mine;
}

void RankGroup::sum(std::span<std::uint64_t>) const {}

int RankGroup::max(int mine) const {
    return mine;
}

std::string RankGroup::report() const {
    return {};
}

} // namespace drumbeat::sim::app
