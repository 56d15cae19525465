#include "precompute/h5_parallel.h"

#include <algorithm>
#include <array>

#include "common/base/error.h"

namespace ca::h5 {

namespace {

// MPI's default handler aborts on error; a checked return still catches a changed handler.
void check_mpi(int rc, const char* what) {
  if (rc != MPI_SUCCESS)
    throw Error(std::string(what) + " failed with MPI error " + std::to_string(rc));
}

}  // namespace

PropertyList mpio_file_access(MPI_Comm comm, MPI_Info info) {
  PropertyList fapl = PropertyList::create(H5P_FILE_ACCESS, "MPI-IO file access");
  check(H5Pset_fapl_mpio(fapl.id(), comm, info), "selecting the MPI-IO file driver");
  // Metadata is flushed only at collective points anyway; writing it collectively is faster.
  check(H5Pset_coll_metadata_write(fapl.id(), true), "enabling collective metadata writes");
  return fapl;
}

PropertyList collective_transfer() {
  PropertyList dxpl = PropertyList::create(H5P_DATASET_XFER, "collective transfer");
  check(H5Pset_dxpl_mpio(dxpl.id(), H5FD_MPIO_COLLECTIVE), "selecting collective MPI-IO transfers");
  return dxpl;
}

int rank_of(MPI_Comm comm) {
  int rank = 0;
  check_mpi(MPI_Comm_rank(comm, &rank), "MPI_Comm_rank");
  return rank;
}

Block block_layout(MPI_Comm comm, hsize_t local_rows) {
  static_assert(sizeof(hsize_t) == sizeof(unsigned long long));
  unsigned long long count = local_rows;
  unsigned long long before = 0;
  unsigned long long total = 0;
  check_mpi(MPI_Exscan(&count, &before, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm), "MPI_Exscan");
  // MPI_Exscan leaves rank 0's result undefined.
  if (rank_of(comm) == 0) before = 0;
  check_mpi(MPI_Allreduce(&count, &total, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm),
            "MPI_Allreduce");
  return {before, count, total};
}

namespace detail {

void require_same_on_all_ranks(MPI_Comm comm, hsize_t a, hsize_t b, const std::string& what) {
  // max(x) and max(-x) in one reduction: equal everywhere iff max == min.
  const std::array<long long, 4> mine = {static_cast<long long>(a), -static_cast<long long>(a),
                                         static_cast<long long>(b), -static_cast<long long>(b)};
  std::array<long long, 4> reduced{};
  check_mpi(MPI_Allreduce(mine.data(), reduced.data(), 4, MPI_LONG_LONG, MPI_MAX, comm),
            "MPI_Allreduce");
  if (reduced[0] != -reduced[1] || reduced[2] != -reduced[3])
    throw Error(what + ": the ranks disagree on the size (" + std::to_string(-reduced[1]) + " to " +
                std::to_string(reduced[0]) + " values, " + std::to_string(-reduced[3]) + " to " +
                std::to_string(reduced[2]) +
                " bytes); replicated data must be the same on every rank");
}

}  // namespace detail

Dataset write_replicated_strings(const Group& parent, std::string_view name,
                                 std::span<const std::string> values, MPI_Comm comm,
                                 const DatasetOptions& options) {
  std::size_t longest = 0;
  for (const std::string& v : values) longest = std::max(longest, v.size());
  detail::require_same_on_all_ranks(comm, values.size(), longest,
                                    "writing strings " + std::string(name));
  Dataset d = parent.create_strings(name, values.size(), longest, options);
  const PropertyList xfer = collective_transfer();
  if (rank_of(comm) == 0) {
    d.write_strings(values, 0, xfer);
  } else {
    d.write_nothing(xfer);
  }
  return d;
}

Dataset write_replicated_text(const Group& parent, std::string_view name, std::string_view text,
                              MPI_Comm comm) {
  detail::require_same_on_all_ranks(comm, 1, text.size(), "writing text " + std::string(name));
  Dataset d = parent.create_text(name, text.size());
  const PropertyList xfer = collective_transfer();
  if (rank_of(comm) == 0) {
    d.write_text(text, xfer);
  } else {
    d.write_nothing(xfer);
  }
  return d;
}

}  // namespace ca::h5
