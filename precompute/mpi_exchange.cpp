#include "precompute/mpi_exchange.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include "common/base/error.h"
#include "precompute/distribution.h"

namespace ca {

namespace {

// A sum on the wire, in 64-bit words: the term count, then per term the light, the
// monomial key and the three coefficients' bits.
constexpr std::size_t kWordsPerTerm = 5;

std::size_t words_of(const SymbolicSum& sum) { return 1 + kWordsPerTerm * sum.size(); }

std::uint64_t* put_sum(const SymbolicSum& sum, std::uint64_t* out) {
  *out++ = sum.size();
  for (const SymbolicTerm& t : sum) {
    *out++ = t.light;
    *out++ = t.monomial.key();
    for (double c : t.coefficient) std::memcpy(out++, &c, sizeof c);
  }
  return out;
}

const std::uint64_t* get_sum(const std::uint64_t* in, SymbolicSum* sum) {
  const std::uint64_t n = *in++;
  sum->resize(n);
  for (SymbolicTerm& t : *sum) {
    t.light = static_cast<std::uint32_t>(in[0]);
    t.monomial = Monomial::from_key(in[1]);
    for (int c = 0; c < 3; ++c) std::memcpy(&t.coefficient[c], &in[2 + c], sizeof(double));
    in += kWordsPerTerm;
  }
  return in;
}

int as_int(std::size_t n) {
  CA_CHECK_LE(n, static_cast<std::size_t>(std::numeric_limits<int>::max()));
  return static_cast<int>(n);
}

// Offsets of consecutive blocks of these sizes; returns their total.
std::size_t prefix_sums(const std::vector<int>& counts, std::vector<int>* at) {
  at->assign(counts.size(), 0);
  std::size_t sum = 0;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    (*at)[r] = as_int(sum);
    sum += static_cast<std::size_t>(counts[r]);
  }
  as_int(sum);
  return sum;
}

// At least n words, in the same memory as before whenever it is large enough.
std::uint64_t* words_for(std::vector<std::uint64_t>* buffer, std::size_t n) {
  if (buffer->size() < n) {
    std::vector<std::uint64_t> larger(n + n / 4);
    buffer->swap(larger);
  }
  return buffer->data();
}

}  // namespace

MpiExchangePeers::MpiExchangePeers(MPI_Comm comm, std::vector<std::uint32_t> patch_starts)
    : comm_(comm), starts_(std::move(patch_starts)) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  CA_CHECK_EQ(starts_.size(), static_cast<std::size_t>(size_) + 1);
}

void MpiExchangePeers::set_needed(std::vector<std::uint32_t> remote_ids) {
  needed_ = remote_ids.size();
  // Sorted ids, contiguous owners: the ids of each owner form one run, in rank order.
  std::vector<std::vector<std::uint32_t>> by_owner(static_cast<std::size_t>(size_));
  for (std::uint32_t id : remote_ids) {
    const auto owner = std::upper_bound(starts_.begin(), starts_.end(), id) - starts_.begin() - 1;
    CA_CHECK(owner >= 0 && owner < size_ && owner != rank_);
    by_owner[static_cast<std::size_t>(owner)].push_back(id);
  }
  requested_ = all_to_all(comm_, by_owner);
  receive_counts_.assign(static_cast<std::size_t>(size_), 0);
  for (int r = 0; r < size_; ++r)
    receive_counts_[static_cast<std::size_t>(r)] = static_cast<int>(by_owner[static_cast<std::size_t>(r)].size());
}

void MpiExchangePeers::fetch(const std::vector<SymbolicSum>& local,
                             std::vector<SymbolicSum>* remote) {
  const double start = MPI_Wtime();
  const std::uint32_t first = starts_[static_cast<std::size_t>(rank_)];
  const auto n = static_cast<std::size_t>(size_);
  std::vector<int> send_words(n, 0), receive_words(n, 0), send_at, receive_at;
  for (std::size_t r = 0; r < n; ++r) {
    std::size_t words = 0;
    for (std::uint32_t id : requested_[r]) {
      CA_CHECK(id >= first && id - first < local.size());
      words += words_of(local[id - first]);
    }
    send_words[r] = as_int(words);
  }
  std::uint64_t* out = words_for(&send_buffer_, prefix_sums(send_words, &send_at));
  for (std::size_t r = 0; r < n; ++r)
    for (std::uint32_t id : requested_[r]) out = put_sum(local[id - first], out);

  const double transfer_start = MPI_Wtime();
  MPI_Alltoall(send_words.data(), 1, MPI_INT, receive_words.data(), 1, MPI_INT, comm_);
  const std::size_t received = prefix_sums(receive_words, &receive_at);
  std::uint64_t* in = words_for(&receive_buffer_, received);
  MPI_Alltoallv(send_buffer_.data(), send_words.data(), send_at.data(), MPI_UINT64_T, in,
                receive_words.data(), receive_at.data(), MPI_UINT64_T, comm_);
  transfer_seconds_ += MPI_Wtime() - transfer_start;
  for (std::size_t r = 0; r < n; ++r) {
    bytes_sent_ += static_cast<std::uint64_t>(send_words[r]) * sizeof(std::uint64_t);
    bytes_received_ += static_cast<std::uint64_t>(receive_words[r]) * sizeof(std::uint64_t);
  }

  // Sums arrive per owner in rank order, each owner's in the requested (sorted) order.
  remote->resize(needed_);
  std::size_t k = 0;
  for (std::size_t r = 0; r < n; ++r) {
    const std::uint64_t* p = in + receive_at[r];
    for (int j = 0; j < receive_counts_[r]; ++j) p = get_sum(p, &(*remote)[k++]);
    CA_CHECK(p == in + receive_at[r] + receive_words[r]);
  }
  CA_CHECK_EQ(k, needed_);
  fetch_seconds_ += MPI_Wtime() - start;
}

std::vector<double> MpiExchangePeers::gather_all(const std::vector<double>& local) {
  return all_gather(comm_, local);
}

std::uint64_t MpiExchangePeers::sum(std::uint64_t local) { return sum_over_ranks(comm_, local); }

}  // namespace ca
