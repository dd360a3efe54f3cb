#pragma once
/// @file mpi_gather.hpp
/// gather_to_root: every rank's items (plain data, sent as bytes) onto rank 0, concatenated in
/// rank order (MPI_Gather of the byte counts, then MPI_Gatherv of the bytes); empty on the other
/// ranks. Collective: every rank of `comm` calls it. `bytes_sent`, when given, adds the bytes a
/// rank other than 0 sent.
/// all_gather: the same onto every rank (MPI_Allgather, MPI_Allgatherv); `counts` gets the
/// items of each rank, `bytes_sent` adds the bytes this rank sent.
/// all_gather_values: `k` doubles from every rank onto every rank, rank r's at [k r, k r + k)
/// (MPI_Allgather); `bytes_sent` adds the bytes this rank sent to the others.
/// all_to_all: `out[r]` to rank r alone (MPI_Alltoall of the byte counts, then MPI_Alltoallv
/// of the bytes); returns what the ranks sent this one, concatenated in rank order;
/// `bytes_sent` adds the bytes this rank sent to the others.
#include "drumbeat/schema/error.hpp"

#include <cstdint>
#include <fmt/format.h>
#include <limits>
#include <mpi.h>
#include <vector>

namespace drumbeat::sim {

/// MPI's counts are int: a gather of more bytes than an int holds is refused on every rank
/// alike (InternalError, the sizes agreed by one MPI_Allreduce first) rather than sent with a
/// wrapped count.
inline void check_gather_bytes(MPI_Comm comm, std::size_t mine, const char* what) {
    std::uint64_t bytes = mine;
    std::uint64_t total = 0;
    MPI_Allreduce(&bytes, &total, 1, MPI_UINT64_T, MPI_SUM, comm);
    if (total > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
        throw InternalError(fmt::format("{}: {} B gathered in one MPI call, more than the {} B "
                                        "an int count holds",
                                        what, total, std::numeric_limits<int>::max()));
    }
}

/// gather_to_root into `all` (resized; its memory kept from call to call: a buffer gathered at
/// every frame is not mapped and faulted in anew each time). `items_by_rank`, when given, gets
/// on rank 0 the items each rank sent.
template <class T>
void gather_to_root(MPI_Comm comm, const std::vector<T>& mine, std::vector<T>& all,
                    std::uint64_t* bytes_sent = nullptr,
                    std::vector<int>* items_by_rank = nullptr) {
    int rank = 0;
    int size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    check_gather_bytes(comm, mine.size() * sizeof(T), "gather_to_root");
    const int bytes = static_cast<int>(mine.size() * sizeof(T));
    std::vector<int> counts(static_cast<std::size_t>(size), 0);
    MPI_Gather(&bytes, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
    std::vector<int> displs(counts.size(), 0);
    for (std::size_t r = 1; r < counts.size(); ++r) {
        displs[r] = displs[r - 1] + counts[r - 1];
    }
    if (items_by_rank != nullptr) {
        items_by_rank->assign(counts.size(), 0);
        for (std::size_t r = 0; r < counts.size(); ++r) {
            (*items_by_rank)[r] = counts[r] / static_cast<int>(sizeof(T));
        }
    }
    if (rank == 0) {
        all.resize(static_cast<std::size_t>(displs.back() + counts.back()) / sizeof(T));
    } else {
        all.clear();
        if (bytes_sent != nullptr) {
            *bytes_sent += static_cast<std::uint64_t>(bytes);
        }
    }
    MPI_Gatherv(mine.data(), bytes, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, 0,
                comm);
}

template <class T>
std::vector<T> gather_to_root(MPI_Comm comm, const std::vector<T>& mine,
                              std::uint64_t* bytes_sent = nullptr) {
    std::vector<T> all;
    gather_to_root(comm, mine, all, bytes_sent);
    return all;
}

inline std::vector<double> all_gather_values(MPI_Comm comm, const double* mine, std::size_t k,
                                             std::uint64_t& bytes_sent) {
    int size = 1;
    MPI_Comm_size(comm, &size);
    std::vector<double> all(k * static_cast<std::size_t>(size));
    MPI_Allgather(mine, static_cast<int>(k), MPI_DOUBLE, all.data(), static_cast<int>(k),
                  MPI_DOUBLE, comm);
    bytes_sent += 8ULL * k * static_cast<std::uint64_t>(size - 1);
    return all;
}

template <class T>
std::vector<T> all_gather(MPI_Comm comm, const std::vector<T>& mine, std::vector<int>& counts,
                          std::uint64_t& bytes_sent) {
    int size = 1;
    MPI_Comm_size(comm, &size);
    const int bytes = static_cast<int>(mine.size() * sizeof(T));
    counts.assign(static_cast<std::size_t>(size), 0);
    MPI_Allgather(&bytes, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
    std::vector<int> displs(counts.size(), 0);
    for (std::size_t r = 1; r < counts.size(); ++r) {
        displs[r] = displs[r - 1] + counts[r - 1];
    }
    const std::size_t total = static_cast<std::size_t>(displs.back() + counts.back());
    std::vector<T> all(total / sizeof(T));
    MPI_Allgatherv(mine.data(), bytes, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE,
                   comm);
    bytes_sent += static_cast<std::uint64_t>(bytes) * static_cast<std::uint64_t>(size - 1);
    for (int& c : counts) {
        c /= static_cast<int>(sizeof(T));
    }
    return all;
}

template <class T>
std::vector<T> all_to_all(MPI_Comm comm, const std::vector<std::vector<T>>& out,
                          std::uint64_t& bytes_sent) {
    int rank = 0;
    int size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    const auto ranks = static_cast<std::size_t>(size);
    std::vector<int> send_counts(ranks, 0), send_displs(ranks, 0);
    std::vector<int> receive_counts(ranks, 0), receive_displs(ranks, 0);
    std::vector<T> send;
    for (std::size_t r = 0; r < ranks; ++r) {
        send_displs[r] = static_cast<int>(send.size() * sizeof(T));
        if (r < out.size()) {
            send.insert(send.end(), out[r].begin(), out[r].end());
            send_counts[r] = static_cast<int>(out[r].size() * sizeof(T));
            if (static_cast<int>(r) != rank) {
                bytes_sent += static_cast<std::uint64_t>(send_counts[r]);
            }
        }
    }
    MPI_Alltoall(send_counts.data(), 1, MPI_INT, receive_counts.data(), 1, MPI_INT, comm);
    for (std::size_t r = 1; r < ranks; ++r) {
        receive_displs[r] = receive_displs[r - 1] + receive_counts[r - 1];
    }
    std::vector<T> in(static_cast<std::size_t>(receive_displs.back() + receive_counts.back()) /
                      sizeof(T));
    MPI_Alltoallv(send.data(), send_counts.data(), send_displs.data(), MPI_BYTE, in.data(),
                  receive_counts.data(), receive_displs.data(), MPI_BYTE, comm);
    return in;
}

} // namespace drumbeat::sim
