// The equations of a precomputed file in GPU storage buffers, streamed chunk by chunk from a
// ModelFile (row-range reads), so the term arrays never sit whole in CPU memory (docs/viewer.md).
//
// Order of streaming: the patches' and sensors' sky visibility trees first (after which
// direct_ready(): a first picture of direct sky and sun can be drawn), then the terms, then
// the transport rows (complete()).
//
// On the way in, each receiver's sky entries and each (receiver, bounce) group's terms are
// reordered by monomial, and the runs of equal monomial are recorded. A run is what the
// separable evaluation sums per light state (Σ c·ℓ over the run) and multiplies by its
// monomial after a material edit (viewer/gpu_evaluator.h). Reordering within a row does not
// change what the row sums to.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/file/model_file.h"
#include "viewer/gl.h"

namespace ca {

struct StreamProgress {
  std::string stage;            // "sky patches", "terms sensors", "transport patches", ...
  std::uint64_t rows_done = 0;  // over all stages
  std::uint64_t rows_total = 0;
};
using StreamProgressCallback = std::function<void(const StreamProgress&)>;

// One receiver set's rows on the GPU. Index arrays are uint32 (counts are checked).
//
//   sky_receiver_runs[i]   first sky run of receiver i      (receivers + 1)
//   sky_run_begin[r]       first sky entry of run r         (sky runs + 1)
//   sky_run_monomial[r]
//   sky_entries            SkyTreeEntry {node, monomial, fraction}, 12 bytes
//   term_group_runs[g]     first term run of group g = i·G + d   (groups + 1)
//   term_run_begin[r]      first term of run r               (term runs + 1)
//   term_run_monomial[r]
//   term_group_begin[g]    first term of group g             (groups + 1)
//   terms                  Term {light, monomial, c[3]}, 20 bytes
//   transport_offsets[i]   first transport entry of receiver i   (receivers + 1)
//   transport              TransportEntry {target, glazing, factor[3]}, 20 bytes
struct GpuReceiverRows {
  std::uint64_t receivers = 0;
  int groups_per_receiver = 1;
  std::uint64_t sky_entries = 0, sky_runs = 0;
  std::uint64_t terms = 0, term_runs = 0;
  std::uint64_t transport_entries = 0;
  gl::Buffer sky_receiver_runs, sky_run_begin, sky_run_monomial, sky_entry_buffer;
  gl::Buffer term_group_runs, term_run_begin, term_run_monomial, term_group_begin, term_buffer;
  gl::Buffer transport_offsets, transport_buffer;
};

class GpuModel {
 public:
  // Reads the tables and allocates the buffers; rows come with stream_next()/stream_all().
  // `file` must outlive the streaming. InputError if a count exceeds the GPU's uint32 indices.
  explicit GpuModel(const ModelFile& file, std::uint64_t chunk_rows = 1 << 20);
  ~GpuModel();
  GpuModel(const GpuModel&) = delete;
  GpuModel& operator=(const GpuModel&) = delete;

  // Uploads the next chunk (at most chunk_rows rows); false once everything is in.
  bool stream_next(const StreamProgressCallback& progress = {});
  void stream_all(const StreamProgressCallback& progress = {});

  bool direct_ready() const;  // every sky tree is in
  bool complete() const;      // everything is in

  const Model& tables() const { return tables_; }  // Model without its rows
  bool has_transport() const { return has_transport_; }
  const GpuReceiverRows& rows(Receivers which) const {
    return which == Receivers::Patches ? patches_ : sensors_;
  }
  std::uint64_t rows_total() const { return rows_total_; }

 private:
  struct Stream;  // the streaming state, gone once complete
  Model tables_;
  bool has_transport_ = false;
  GpuReceiverRows patches_, sensors_;
  std::uint64_t rows_total_ = 0;
  std::unique_ptr<Stream> stream_;
};

}  // namespace ca
