#include "precompute/distribution.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/base/error.h"

namespace ca {

std::vector<std::uint32_t> balanced_ranges(std::span<const double> cost, int parts) {
  CA_CHECK_GE(parts, 1);
  double total = 0;
  for (double c : cost) total += c;
  std::vector<std::uint32_t> starts{0};
  double done = 0;
  std::size_t i = 0;
  for (int p = 1; p < parts; ++p) {
    // The first index at which the running cost reaches p/parts of the total.
    const double target = total * p / parts;
    while (i < cost.size() && done + 0.5 * cost[i] < target) done += cost[i++];
    starts.push_back(static_cast<std::uint32_t>(i));
  }
  starts.push_back(static_cast<std::uint32_t>(cost.size()));
  return starts;
}

double estimated_rays(const Vec3& normal, const RayBudget& budget) {
  const double theta = std::acos(std::clamp(normal.z, -1.0, 1.0));
  const double sky_front = 1 - theta / kPi;  // of the upper hemisphere
  const double ground_front = theta / kPi;   // of the lower one
  const double sky_leaves = 4 * std::pow(4.0, budget.sky_level);
  const double per_point =
      budget.rays_per_point * (sky_front + ground_front) * sky_leaves +
      static_cast<double>(budget.emitter_patches + budget.point_lights);
  return budget.points * per_point + budget.form_factor_rays;
}

WorkSplit split_work(std::span<const double> patch_cost, std::span<const double> sensor_cost,
                     int parts) {
  std::vector<double> cost(patch_cost.begin(), patch_cost.end());
  cost.insert(cost.end(), sensor_cost.begin(), sensor_cost.end());
  const std::vector<std::uint32_t> starts = balanced_ranges(cost, parts);
  const auto patches = static_cast<std::uint32_t>(patch_cost.size());
  WorkSplit split;
  for (std::size_t p = 0; p < starts.size(); ++p) {
    split.patch_starts.push_back(std::min(starts[p], patches));
    split.sensor_starts.push_back(std::max(starts[p], patches) - patches);
    if (p + 1 < starts.size()) {
      double sum = 0;
      for (std::uint32_t i = starts[p]; i < starts[p + 1]; ++i) sum += cost[i];
      split.cost.push_back(sum);
    }
  }
  return split;
}

int rank_in(MPI_Comm comm) {
  int r = 0;
  MPI_Comm_rank(comm, &r);
  return r;
}

int ranks_in(MPI_Comm comm) {
  int n = 1;
  MPI_Comm_size(comm, &n);
  return n;
}

namespace {

int as_count(std::size_t n) {
  CA_CHECK_LE(n, static_cast<std::size_t>(std::numeric_limits<int>::max()));
  return static_cast<int>(n);
}

std::vector<int> displacements(const std::vector<int>& counts) {
  std::vector<int> d(counts.size(), 0);
  std::size_t sum = 0;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    d[r] = as_count(sum);
    sum += static_cast<std::size_t>(counts[r]);
  }
  as_count(sum);
  return d;
}

}  // namespace

template <class T>
std::vector<std::vector<T>> all_to_all(MPI_Comm comm, const std::vector<std::vector<T>>& out) {
  const int n = ranks_in(comm);
  CA_CHECK_EQ(out.size(), static_cast<std::size_t>(n));
  std::vector<int> send_counts(out.size()), receive_counts(out.size());
  std::vector<T> send;
  for (std::size_t r = 0; r < out.size(); ++r) {
    send_counts[r] = as_count(out[r].size());
    send.insert(send.end(), out[r].begin(), out[r].end());
  }
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, receive_counts.data(), 1, MPI_INT, comm);
  const std::vector<int> send_at = displacements(send_counts);
  const std::vector<int> receive_at = displacements(receive_counts);
  std::size_t total = 0;
  for (int c : receive_counts) total += static_cast<std::size_t>(c);
  std::vector<T> received(total);
  MPI_Alltoallv(send.data(), send_counts.data(), send_at.data(), mpi_type<T>(), received.data(),
                receive_counts.data(), receive_at.data(), mpi_type<T>(), comm);
  std::vector<std::vector<T>> in(out.size());
  for (std::size_t r = 0; r < out.size(); ++r)
    in[r].assign(received.begin() + receive_at[r],
                 received.begin() + receive_at[r] + receive_counts[r]);
  return in;
}

template <class T>
std::vector<T> all_gather(MPI_Comm comm, const std::vector<T>& local) {
  const int n = ranks_in(comm);
  std::vector<int> counts(static_cast<std::size_t>(n));
  const int mine = as_count(local.size());
  MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  const std::vector<int> at = displacements(counts);
  std::size_t total = 0;
  for (int c : counts) total += static_cast<std::size_t>(c);
  std::vector<T> all(total);
  MPI_Allgatherv(local.data(), mine, mpi_type<T>(), all.data(), counts.data(), at.data(),
                 mpi_type<T>(), comm);
  return all;
}

template std::vector<std::vector<std::uint32_t>> all_to_all(
    MPI_Comm, const std::vector<std::vector<std::uint32_t>>&);
template std::vector<std::vector<std::uint64_t>> all_to_all(
    MPI_Comm, const std::vector<std::vector<std::uint64_t>>&);
template std::vector<double> all_gather(MPI_Comm, const std::vector<double>&);
template std::vector<std::uint64_t> all_gather(MPI_Comm, const std::vector<std::uint64_t>&);

std::uint64_t sum_over_ranks(MPI_Comm comm, std::uint64_t local) {
  std::uint64_t out = 0;
  MPI_Allreduce(&local, &out, 1, MPI_UINT64_T, MPI_SUM, comm);
  return out;
}

std::uint64_t max_over_ranks(MPI_Comm comm, std::uint64_t local) {
  std::uint64_t out = 0;
  MPI_Allreduce(&local, &out, 1, MPI_UINT64_T, MPI_MAX, comm);
  return out;
}

void max_over_ranks(MPI_Comm comm, std::vector<std::uint8_t>* values) {
  MPI_Allreduce(MPI_IN_PLACE, values->data(), as_count(values->size()), MPI_UINT8_T, MPI_MAX, comm);
}

std::string broadcast(MPI_Comm comm, const std::string& text) {
  std::uint64_t n = text.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, 0, comm);
  std::string out = rank_in(comm) == 0 ? text : std::string(n, '\0');
  MPI_Bcast(out.data(), as_count(n), MPI_CHAR, 0, comm);
  return out;
}

}  // namespace ca
