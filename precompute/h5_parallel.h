// Parallel HDF5 output over common/file/h5.h: MPI-IO file access, collective transfers, and
// block writes in which each rank contributes a contiguous run of rows at an offset given
// by an exclusive prefix sum of the ranks' row counts (rank order = row order).
//
// THE RULE (as in HighFive's MPI example): with a file opened through mpio_file_access(),
// every rank of the communicator takes part, in the same order and with the same
// arguments, in every operation that touches metadata:
//   File::create/open/close (and AtomicFile's constructor, close, commit), create_group,
//   create_dataset / create_strings / create_text and the write_* helpers that create,
//   set_attribute (every rank passes the same value), append / resize_rows (H5Dset_extent),
//   and every Dataset write made with collective_transfer() (a rank with nothing to
//   contribute calls write_rows with empty data, or write_nothing).
// Only the raw data a rank contributes may differ. A rank that skips one of these hangs the
// others or corrupts the file. Reading metadata (exists, shape, attributes) is fine alone.
// Datasets and groups must be destroyed before the file is closed (see File::close).
//
// Compression: HDF5 1.10.2 and later write filtered (shuffle + deflate) chunked datasets
// in parallel, but only with collective transfers; all helpers here use them, so
// DatasetOptions::deflate_level works as in serial. Verified on this build (1.10.8,
// Open MPI 4.1) by tests/precompute/h5_parallel_test.cpp, including chunks that straddle
// the boundary between two ranks' blocks.
#pragma once

#include <span>
#include <string>
#include <string_view>

// Brings <mpi.h> too: HDF5's parallel build includes it after defining OMPI_SKIP_MPICXX, so
// the MPI C++ bindings (and libmpi_cxx) stay out. Including <mpi.h> before it would not.
#include "common/file/h5.h"

#ifndef H5_HAVE_PARALLEL
#error "precompute needs the parallel HDF5 build (Debian: libhdf5-openmpi-dev)"
#endif

namespace ca::h5 {

// File-access list for the MPI-IO driver on `comm` (duplicated by HDF5), with collective
// metadata writes. Pass it to File::create/open or AtomicFile.
PropertyList mpio_file_access(MPI_Comm comm, MPI_Info info = MPI_INFO_NULL);
// Transfer list for collective raw-data I/O (H5FD_MPIO_COLLECTIVE).
PropertyList collective_transfer();

// Where one rank's block of rows sits in the whole dataset.
struct Block {
  hsize_t first = 0;  // rows held by lower ranks (MPI_Exscan of counts; 0 on rank 0)
  hsize_t count = 0;  // this rank's rows
  hsize_t total = 0;  // rows over all ranks (MPI_Allreduce)
};
// Collective.
Block block_layout(MPI_Comm comm, hsize_t local_rows);

int rank_of(MPI_Comm comm);

namespace detail {
// Throws Error(what ...) on every rank unless `a` and `b` are the same on all ranks: the
// replicated writers check the rule above instead of hanging or writing garbage.
void require_same_on_all_ranks(MPI_Comm comm, hsize_t a, hsize_t b, const std::string& what);
}  // namespace detail

// Collective: creates `name` under `parent` holding all ranks' `local` rows in rank order,
// and writes each rank's block collectively. 1-D: write_blocks. n x cols:
// write_row_blocks, local.size() a multiple of cols. A rank may contribute no rows.
template <NumberRange R>
Dataset write_row_blocks(const Group& parent, std::string_view name, const R& local, hsize_t cols,
                         MPI_Comm comm, const DatasetOptions& options = {}) {
  const Block block =
      block_layout(comm, detail::rows_of(static_cast<hsize_t>(std::ranges::size(local)), cols));
  Dataset d = parent.create_dataset<RangeValue<R>>(name, {block.total, cols}, options);
  d.write_rows(block.first, local, collective_transfer());
  return d;
}

template <NumberRange R>
Dataset write_blocks(const Group& parent, std::string_view name, const R& local, MPI_Comm comm,
                     const DatasetOptions& options = {}) {
  const Block block = block_layout(comm, static_cast<hsize_t>(std::ranges::size(local)));
  Dataset d = parent.create_dataset<RangeValue<R>>(name, {block.total}, options);
  d.write_rows(block.first, local, collective_transfer());
  return d;
}

// Collective: `data` is the same on every rank (small tables); rank 0 writes it, the others
// take part with nothing. Sizes that differ between ranks: Error on every rank.
template <NumberRange R>
Dataset write_replicated(const Group& parent, std::string_view name, const R& data, MPI_Comm comm,
                         const DatasetOptions& options = {}) {
  const hsize_t n = static_cast<hsize_t>(std::ranges::size(data));
  detail::require_same_on_all_ranks(comm, n, 0, "writing " + std::string(name));
  Dataset d = parent.create_dataset<RangeValue<R>>(name, {n}, options);
  const PropertyList xfer = collective_transfer();
  if (rank_of(comm) == 0) {
    d.write_rows(0, data, xfer);
  } else {
    d.write_nothing(xfer);
  }
  return d;
}

// The same for string datasets (material names) and text (the JSON report).
Dataset write_replicated_strings(const Group& parent, std::string_view name,
                                 std::span<const std::string> values, MPI_Comm comm,
                                 const DatasetOptions& options = {});
Dataset write_replicated_text(const Group& parent, std::string_view name, std::string_view text,
                              MPI_Comm comm);

}  // namespace ca::h5
