// The model file written collectively by the ranks of a distributed precompute (docs/distributed.md,
// docs/file-format.md): every rank holds the tables and its contiguous range of receiver rows; the rows go
// to offsets from a prefix sum over the ranks, so the file is the one write_model() makes
// from the whole model, whatever the rank count.
#pragma once

#include <mpi.h>

#include <filesystem>

#include "common/evaluation/model.h"
#include "common/file/model_file.h"

namespace ca {

// Collective. `local` as run_precompute(..., comm) returns it (ranks in rank order hold
// consecutive receiver ranges). Written under one temporary beside `path` (rank 0's
// unique_temp_path, common/file/atomic_write.h) and renamed by rank 0 only after
// every rank finished and `complete` is set. Throws h5::Error / InternalError like
// write_model(); a rank that throws leaves the others in a collective, so callers abort the
// job (MPI_Abort), which leaves at most the temporary ("path.tmp.PID.RANDOM").
void write_model_parallel(const Model& local, const std::filesystem::path& path, MPI_Comm comm,
                          const ModelWriteOptions& options = {});

}  // namespace ca
