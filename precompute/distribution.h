// How a distributed precompute splits its work (design §7), and the few MPI collectives it
// uses, typed. Ranks own contiguous ranges of the global patch order (make_patches keeps
// each surface's patches together, so a range is a few whole surfaces: spatially coherent)
// and of the sensors; the ranges depend on the rank count, the results do not.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace ca {

// Splits [0, cost.size()) into `parts` contiguous ranges of about equal total cost:
// returns parts + 1 starts (first 0, last cost.size()). Ranges may be empty.
std::vector<std::uint32_t> balanced_ranges(std::span<const double> cost, int parts);

int rank_in(MPI_Comm comm);
int ranks_in(MPI_Comm comm);

template <class T>
MPI_Datatype mpi_type();
template <> inline MPI_Datatype mpi_type<std::uint8_t>() { return MPI_UINT8_T; }
template <> inline MPI_Datatype mpi_type<std::uint32_t>() { return MPI_UINT32_T; }
template <> inline MPI_Datatype mpi_type<std::uint64_t>() { return MPI_UINT64_T; }
template <> inline MPI_Datatype mpi_type<double>() { return MPI_DOUBLE; }

// Collective: element r of `out` goes to rank r; returns what each rank sent here.
template <class T>
std::vector<std::vector<T>> all_to_all(MPI_Comm comm, const std::vector<std::vector<T>>& out);

// Collective: every rank's `local`, concatenated in rank order, on every rank.
template <class T>
std::vector<T> all_gather(MPI_Comm comm, const std::vector<T>& local);

std::uint64_t sum_over_ranks(MPI_Comm comm, std::uint64_t local);
std::uint64_t max_over_ranks(MPI_Comm comm, std::uint64_t local);
// Element-wise maximum over ranks, on every rank.
void max_over_ranks(MPI_Comm comm, std::vector<std::uint8_t>* values);
// Rank 0's text on every rank.
std::string broadcast(MPI_Comm comm, const std::string& text);

}  // namespace ca
