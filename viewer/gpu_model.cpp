#include "viewer/gpu_model.h"

#include <algorithm>
#include <limits>
#include <span>

#include "common/base/error.h"

namespace ca {

namespace {

enum class Kind { Sky, Terms, Transport };

struct Stage {
  Kind kind;
  Receivers which;
};

constexpr Stage kStages[] = {
    {Kind::Sky, Receivers::Patches},       {Kind::Sky, Receivers::Sensors},
    {Kind::Terms, Receivers::Patches},     {Kind::Terms, Receivers::Sensors},
    {Kind::Transport, Receivers::Patches}, {Kind::Transport, Receivers::Sensors},
};
constexpr std::size_t kStageCount = sizeof(kStages) / sizeof(kStages[0]);

std::string stage_name(const Stage& s) {
  const char* kind = s.kind == Kind::Sky ? "sky" : s.kind == Kind::Terms ? "terms" : "transport";
  return std::string(kind) + " " + to_string(s.which);
}

void require_u32(std::uint64_t count, const std::string& what, const ModelFile& file) {
  if (count >= std::numeric_limits<std::uint32_t>::max())
    throw InputError(file.path().string() + ": " + what + ": " + std::to_string(count) +
                     " rows exceed the viewer's 32-bit GPU indices");
}

std::uint32_t u32(std::uint64_t v) { return static_cast<std::uint32_t>(v); }

gl::Buffer u32_buffer(const std::vector<std::uint32_t>& v) {
  return gl::Buffer(v.size() * sizeof(std::uint32_t), v.data());
}

}  // namespace

struct GpuModel::Stream {
  const ModelFile* file = nullptr;
  std::uint64_t chunk_rows = 0;
  std::size_t stage = 0;
  bool stage_open = false;
  std::vector<std::uint64_t> offsets;  // of the open stage: per receiver or per group
  std::size_t cursor = 0;              // next row of `offsets` to stream
  std::vector<std::uint32_t> owner_runs, run_begin, run_monomial;
  std::uint64_t rows_done = 0;
};

GpuModel::GpuModel(const ModelFile& file, std::uint64_t chunk_rows)
    : tables_(file.tables()),
      has_transport_(file.has_transport()),
      stream_(std::make_unique<Stream>()) {
  CA_CHECK_GT(chunk_rows, 0u);
  stream_->file = &file;
  stream_->chunk_rows = chunk_rows;
  for (Receivers which : {Receivers::Patches, Receivers::Sensors}) {
    GpuReceiverRows& r = which == Receivers::Patches ? patches_ : sensors_;
    r.receivers = file.receiver_count(which);
    r.groups_per_receiver = file.bounce_groups(which);
    r.sky_entries = file.sky_entry_count(which);
    r.terms = file.term_count(which);
    r.transport_entries = file.transport_entry_count(which);
    const std::string set = to_string(which);
    require_u32(r.sky_entries, set + " sky entries", file);
    require_u32(r.terms, set + " terms", file);
    require_u32(r.transport_entries, set + " transport entries", file);
    require_u32(r.receivers * static_cast<std::uint64_t>(r.groups_per_receiver) + 1,
                set + " groups", file);
    r.sky_entry_buffer = gl::Buffer(r.sky_entries * sizeof(SkyTreeEntry));
    r.term_buffer = gl::Buffer(r.terms * sizeof(Term));
    r.transport_buffer = gl::Buffer(r.transport_entries * sizeof(TransportEntry));
    rows_total_ += r.sky_entries + r.terms + r.transport_entries;
  }
  static_assert(sizeof(SkyTreeEntry) == 12 && sizeof(Term) == 20 && sizeof(TransportEntry) == 20,
                "the shaders' std430 structs assume these sizes");
}

GpuModel::~GpuModel() = default;

bool GpuModel::direct_ready() const { return !stream_ || stream_->stage >= 2; }
bool GpuModel::complete() const { return !stream_; }

void GpuModel::stream_all(const StreamProgressCallback& progress) {
  while (stream_next(progress)) {
  }
}

bool GpuModel::stream_next(const StreamProgressCallback& progress) {
  if (!stream_) return false;
  Stream& s = *stream_;
  const ModelFile& file = *s.file;
  // (Transport stages are skipped in a file without transport rows, below.)
  const Stage stage = kStages[s.stage];
  GpuReceiverRows& r = stage.which == Receivers::Patches ? patches_ : sensors_;
  if (!s.stage_open) {
    const std::uint64_t n = stage.kind == Kind::Terms
                                ? r.receivers * static_cast<std::uint64_t>(r.groups_per_receiver)
                                : r.receivers;
    s.offsets.assign(n + 1, 0);
    if (stage.kind == Kind::Sky) file.read_sky_offsets(stage.which, 0, s.offsets);
    if (stage.kind == Kind::Terms) file.read_term_offsets(stage.which, 0, s.offsets);
    if (stage.kind == Kind::Transport) file.read_transport_offsets(stage.which, 0, s.offsets);
    s.cursor = 0;
    s.owner_runs.clear();
    s.run_begin.clear();
    s.run_monomial.clear();
    s.stage_open = true;
  }

  // Whole rows (receivers or groups) up to chunk_rows entries, at least one row.
  const std::size_t rows = s.offsets.size() - 1;
  const std::size_t first = s.cursor;
  std::size_t last = first + 1;
  while (last < rows && s.offsets[last + 1] - s.offsets[first] <= s.chunk_rows) ++last;
  if (first >= rows) last = first;
  const std::uint64_t begin = s.offsets[first], end = s.offsets[last];
  const std::size_t count = static_cast<std::size_t>(end - begin);

  // Sorts each row's entries by monomial and records the runs of equal monomial.
  auto record_runs = [&](auto& entries) {
    for (std::size_t row = first; row < last; ++row) {
      const auto b = entries.begin() + static_cast<std::ptrdiff_t>(s.offsets[row] - begin);
      const auto e = entries.begin() + static_cast<std::ptrdiff_t>(s.offsets[row + 1] - begin);
      std::stable_sort(b, e, [](const auto& x, const auto& y) { return x.monomial < y.monomial; });
      s.owner_runs.push_back(u32(s.run_begin.size()));
      for (auto it = b; it != e; ++it)
        if (it == b || it->monomial != (it - 1)->monomial) {
          s.run_begin.push_back(u32(s.offsets[row] + static_cast<std::uint64_t>(it - b)));
          s.run_monomial.push_back(it->monomial);
        }
    }
  };
  if (stage.kind == Kind::Sky) {
    std::vector<SkyTreeEntry> entries(count);
    file.read_sky_entries(stage.which, begin, entries);
    record_runs(entries);
    r.sky_entry_buffer.upload(begin * sizeof(SkyTreeEntry), count * sizeof(SkyTreeEntry),
                              entries.data());
  } else if (stage.kind == Kind::Terms) {
    std::vector<Term> terms(count);
    file.read_terms(stage.which, begin, terms);
    record_runs(terms);
    r.term_buffer.upload(begin * sizeof(Term), count * sizeof(Term), terms.data());
  } else {
    std::vector<TransportEntry> entries(count);
    file.read_transport(stage.which, begin, entries);
    r.transport_buffer.upload(begin * sizeof(TransportEntry), count * sizeof(TransportEntry),
                              entries.data());
  }
  s.cursor = last;
  s.rows_done += count;

  if (s.cursor == rows) {  // the stage's index buffers, now that their sizes are known
    std::vector<std::uint32_t> offsets32(s.offsets.size());
    std::transform(s.offsets.begin(), s.offsets.end(), offsets32.begin(), u32);
    s.owner_runs.push_back(u32(s.run_begin.size()));
    const std::uint64_t run_count = s.run_monomial.size();
    s.run_begin.push_back(u32(s.offsets.back()));
    if (stage.kind == Kind::Sky) {
      r.sky_runs = run_count;
      r.sky_receiver_runs = u32_buffer(s.owner_runs);
      r.sky_run_begin = u32_buffer(s.run_begin);
      r.sky_run_monomial = u32_buffer(s.run_monomial);
    } else if (stage.kind == Kind::Terms) {
      r.term_runs = run_count;
      r.term_group_runs = u32_buffer(s.owner_runs);
      r.term_run_begin = u32_buffer(s.run_begin);
      r.term_run_monomial = u32_buffer(s.run_monomial);
      r.term_group_begin = u32_buffer(offsets32);
    } else {
      r.transport_offsets = u32_buffer(offsets32);
    }
    s.stage_open = false;
    ++s.stage;
  }
  if (progress) progress({stage_name(stage), s.rows_done, rows_total_});
  while (s.stage < kStageCount && kStages[s.stage].kind == Kind::Transport && !has_transport_)
    ++s.stage;
  if (s.stage == kStageCount) stream_.reset();
  return true;
}

}  // namespace ca
