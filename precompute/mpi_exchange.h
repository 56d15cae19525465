// ExchangePeers over MPI (docs/distributed.md): between bounces a rank receives the previous-bounce
// sums of exactly the remote patches its rows read. The ids are sent to their owners once
// (MPI_Alltoallv); every bounce each owner serialises the requested sums for each requester
// and one MPI_Alltoallv moves them. The send and receive buffers are kept from bounce to
// bounce: Open MPI moves a buffer it has seen before about 20 times faster than fresh memory
// (measured here: 26 MB in 0.01 s against 0.2–0.4 s).
#pragma once

#include <mpi.h>

#include <cstdint>
#include <vector>

#include "precompute/symbolic_exchange.h"

namespace ca {

class MpiExchangePeers final : public ExchangePeers {
 public:
  // `patch_starts` (size ranks + 1): rank r owns patches [patch_starts[r], patch_starts[r+1]).
  MpiExchangePeers(MPI_Comm comm, std::vector<std::uint32_t> patch_starts);

  void set_needed(std::vector<std::uint32_t> remote_ids) override;
  void fetch(const std::vector<SymbolicSum>& local, std::vector<SymbolicSum>* remote) override;
  std::vector<double> gather_all(const std::vector<double>& local) override;
  std::uint64_t sum(std::uint64_t local) override;

  // What this rank moved so far: remote patches it reads, bytes it sent and received in
  // fetch() over all bounces, and the wall seconds fetch() took: all of it (packing,
  // transfer, unpacking), and the transfer alone (with the wait for the slowest rank).
  std::uint64_t remote_patches() const { return needed_; }
  std::uint64_t bytes_sent() const { return bytes_sent_; }
  std::uint64_t bytes_received() const { return bytes_received_; }
  double fetch_seconds() const { return fetch_seconds_; }
  double transfer_seconds() const { return transfer_seconds_; }

 private:
  MPI_Comm comm_;
  int rank_ = 0;
  int size_ = 1;
  std::vector<std::uint32_t> starts_;
  std::vector<std::vector<std::uint32_t>> requested_;  // per rank: local patches it needs
  std::vector<int> receive_counts_;                   // per rank: ids we get from it
  // Kept between bounces.
  std::vector<std::uint64_t> send_buffer_, receive_buffer_;
  std::uint64_t needed_ = 0;
  std::uint64_t bytes_sent_ = 0;
  std::uint64_t bytes_received_ = 0;
  double fetch_seconds_ = 0;
  double transfer_seconds_ = 0;
};

}  // namespace ca
