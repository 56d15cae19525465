#include "precompute/model_writer.h"

#include "common/file/atomic_write.h"
#include "precompute/distribution.h"
#include "precompute/h5_parallel.h"

namespace ca {

namespace {

const ReceiverEquations& equations_of(const Model& model, Receivers which) {
  return which == Receivers::Patches ? model.equations.patches : model.equations.sensors;
}

const TransportRows& transport_of(const Model& model, Receivers which) {
  return which == Receivers::Patches ? model.patch_transport : model.sensor_transport;
}

// Rows held by lower ranks.
std::uint64_t rows_before(MPI_Comm comm, std::uint64_t local) {
  std::uint64_t before = 0;
  MPI_Exscan(&local, &before, 1, MPI_UINT64_T, MPI_SUM, comm);
  return rank_in(comm) == 0 ? 0 : before;
}

}  // namespace

void write_model_parallel(const Model& local, const std::filesystem::path& path, MPI_Comm comm,
                          const ModelWriteOptions& options) {
  constexpr Receivers kSets[] = {Receivers::Patches, Receivers::Sensors};
  const bool last = rank_in(comm) == ranks_in(comm) - 1;
  ModelLayout layout = model_layout(local, options);
  for (Receivers which : kSets) {
    ReceiverLayout& r = layout.receivers(which);
    r.receivers = sum_over_ranks(comm, r.receivers);
    r.sky_entries = sum_over_ranks(comm, r.sky_entries);
    r.terms = sum_over_ranks(comm, r.terms);
    r.transport_entries = sum_over_ranks(comm, r.transport_entries);
  }

  // One temporary for all ranks (the create is collective), unique to this job: rank 0 names it.
  const std::filesystem::path temp =
      broadcast(comm, rank_in(comm) == 0 ? unique_temp_path(path).string() : std::string());
  h5::AtomicFile out(path, h5::checksummed_file_access(h5::mpio_file_access(comm)),
                     rank_in(comm) == 0, temp);
  const h5::File& file = out.file();
  const h5::PropertyList xfer = h5::collective_transfer();
  RowWriteOptions rows;
  rows.block_rows = 0;  // one write per dataset: every rank makes the same calls
  create_model_layout(file, layout, options);
  write_model_tables(file, layout, local, rank_in(comm) == 0, xfer);
  for (Receivers which : kSets) {
    const ReceiverEquations& eq = equations_of(local, which);
    EquationRowsAt at;
    at.first_receiver = rows_before(comm, eq.size());
    at.first_sky_entry = rows_before(comm, eq.sky_entries.size());
    at.first_term = rows_before(comm, eq.terms.size());
    at.ends_set = last;
    write_equation_rows(file, layout, which, eq, at, rows, xfer);
  }
  if (layout.transport) {
    for (Receivers which : kSets) {
      const TransportRows& tr = transport_of(local, which);
      TransportRowsAt at;
      at.first_receiver = rows_before(comm, tr.offsets.size() - 1);
      at.first_entry = rows_before(comm, tr.entries.size());
      at.ends_set = last;
      write_transport_rows(file, layout, which, tr, at, rows, xfer);
    }
  }
  mark_model_complete(file);
  out.close();
  MPI_Barrier(comm);
  out.commit();
}

}  // namespace ca
