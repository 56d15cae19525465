// How a distributed precompute splits its work (docs/distributed.md), and the few MPI collectives it
// uses, typed. Ranks own contiguous ranges of the global patch order (make_patches keeps
// each surface's patches together, so a range is a few whole surfaces: spatially coherent)
// and of the sensors, balanced by the rays they will cast; the ranges depend on the rank
// count, the results do not.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/base/types.h"

namespace ca {

// What a receiver's rays are, for estimating their cost before any is cast.
struct RayBudget {
  int sky_level = 6;  // the dome's leaves: 4^(level+1) over each hemisphere (sky, ground)
  int points = 1;              // sample points on the receiver
  int rays_per_point = 1;      // per point and node
  int form_factor_rays = 256;  // its form-factor row
  std::size_t emitter_patches = 0;  // a shadow ray each, per point
  std::size_t point_lights = 0;     // a shadow ray each, per point
};

// Rays a receiver with this unit normal (z up) casts: the direct light traces one ray per
// point and dome leaf in front of the receiver, above the horizon (the sky) and mirrored below
// it (the ground), blocked or not (none is skipped): every orientation costs the same. The
// part of a hemisphere in front of a plane through its centre is the lune fraction
// 1 − θ/π (θ: the angle between the normal and the hemisphere's pole).
double estimated_rays(const Vec3& normal, const RayBudget& budget);

// Contiguous shares of the patches and the sensors: the list "patches, then sensors" is split
// into `parts` ranges of about equal total cost, so the last ranks may get every sensor.
// Starts have parts + 1 entries (first 0, last the count); `cost` is each part's total.
struct WorkSplit {
  std::vector<std::uint32_t> patch_starts;
  std::vector<std::uint32_t> sensor_starts;
  std::vector<double> cost;
};
WorkSplit split_work(std::span<const double> patch_cost, std::span<const double> sensor_cost,
                     int parts);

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
