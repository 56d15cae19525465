#include "precompute/checkpoint.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <system_error>
#include <type_traits>

#include "common/base/error.h"
#include "common/file/atomic_write.h"

namespace ca {

namespace {

constexpr const char* kMarker = "checkpoint.json";
constexpr const char* kFormat = "ca-precompute checkpoint 1";
constexpr const char* kBlockExtension = ".ckpt";
constexpr char kMagic[8] = {'C', 'A', 'C', 'K', 'P', 'T', '1', '\n'};

std::uint64_t fnv1a(const char* data, std::size_t size) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

// --- bytes ----------------------------------------------------------------------------------

class Bytes {
 public:
  template <class T>
  void put(T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    char raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    text_.append(raw, sizeof(T));
  }
  void put_text(const std::string& s) {
    put<std::uint64_t>(s.size());
    text_ += s;
  }
  std::string& text() { return text_; }

 private:
  std::string text_;
};

// Reads what Bytes wrote; any read past the end makes ok() false (and returns zeros).
class Reader {
 public:
  explicit Reader(const std::string& text) : text_(text) {}
  template <class T>
  T get() {
    T value{};
    if (!ok_ || text_.size() - pos_ < sizeof(T)) {
      ok_ = false;
      return value;
    }
    std::memcpy(&value, text_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  // A count of items of at least `min_bytes` each: more than the bytes left is damage.
  std::size_t count(std::size_t min_bytes) {
    const auto n = get<std::uint64_t>();
    if (n > (text_.size() - pos_) / min_bytes) ok_ = false;
    return ok_ ? static_cast<std::size_t>(n) : 0;
  }
  std::string get_text() {
    const std::size_t n = count(1);
    std::string s = ok_ ? text_.substr(pos_, n) : std::string();
    pos_ += n;
    return s;
  }
  bool ok() const { return ok_; }
  bool at_end() const { return pos_ == text_.size(); }

 private:
  const std::string& text_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// --- results --------------------------------------------------------------------------------

void put_glazing(Bytes& b, const GlazingSymbol& g) {
  b.put<std::uint64_t>(g.crossings().size());
  for (const GlazingCrossing& c : g.crossings()) {
    b.put(c.material.value);
    b.put(c.count);
  }
}

GlazingSymbol get_glazing(Reader& r) {
  GlazingSymbol g;
  const std::size_t n = r.count(8);
  for (std::size_t i = 0; i < n && r.ok(); ++i) {
    const auto material = r.get<std::uint32_t>();
    const auto times = r.get<std::uint32_t>();
    if (material == MaterialId::invalid().value || times == 0) return g;
    g.add(MaterialId(material), times);
  }
  return g;
}

void put_result(Bytes& b, const ReceiverDirectLight& d) {
  b.put<std::uint64_t>(d.sky.size());
  for (const SkyVisibility& v : d.sky) {
    b.put(v.node.value);
    put_glazing(b, v.glazing);
    b.put(v.fraction);
  }
  b.put<std::uint64_t>(d.terms.size());
  for (const DirectTerm& t : d.terms) {
    b.put(static_cast<std::uint8_t>(t.source));
    b.put(t.index);
    put_glazing(b, t.glazing);
    b.put(t.coefficient);
  }
  b.put(d.rays);
  b.put(d.rays_culled);
  b.put(d.rays_unoccluded);
  b.put(static_cast<std::uint8_t>(d.path));
}

void get_result(Reader& r, ReceiverDirectLight* d) {
  d->sky.resize(r.count(20));
  for (SkyVisibility& v : d->sky) {
    v.node = SkyNodeId(r.get<std::uint32_t>());
    v.glazing = get_glazing(r);
    v.fraction = r.get<double>();
  }
  d->terms.resize(r.count(21));
  for (DirectTerm& t : d->terms) {
    const auto source = r.get<std::uint8_t>();
    t.source = static_cast<DirectTerm::Source>(source > 2 ? 0 : source);
    t.index = r.get<std::uint32_t>();
    t.glazing = get_glazing(r);
    t.coefficient = r.get<double>();
  }
  d->rays = r.get<std::uint64_t>();
  d->rays_culled = r.get<std::uint64_t>();
  d->rays_unoccluded = r.get<std::uint64_t>();
  const auto path = r.get<std::uint8_t>();
  d->path = static_cast<ReceiverDirectLight::Path>(path > 3 ? 0 : path);
}

void put_result(Bytes& b, const FormFactorRow& row) {
  b.put<std::uint64_t>(row.entries.size());
  for (const FormFactorEntry& e : row.entries) {
    b.put(e.patch.value);
    put_glazing(b, e.glazing);
    b.put(e.value);
  }
  b.put<std::uint64_t>(row.escapes.size());
  for (const EscapeEntry& e : row.escapes) {
    put_glazing(b, e.glazing);
    b.put(e.fraction);
  }
  b.put(row.rays);
  b.put(row.back_hits);
}

void get_result(Reader& r, FormFactorRow* row) {
  row->entries.resize(r.count(20));
  for (FormFactorEntry& e : row->entries) {
    e.patch = PatchId(r.get<std::uint32_t>());
    e.glazing = get_glazing(r);
    e.value = r.get<double>();
  }
  row->escapes.resize(r.count(16));
  for (EscapeEntry& e : row->escapes) {
    e.glazing = get_glazing(r);
    e.fraction = r.get<double>();
  }
  row->rays = r.get<std::uint32_t>();
  row->back_hits = r.get<std::uint32_t>();
}

void put_result(Bytes& b, const SymbolicSum& sum) {
  b.put<std::uint64_t>(sum.size());
  for (const SymbolicTerm& t : sum) {
    b.put(t.light);
    b.put(t.monomial.key());
    for (double c : t.coefficient) b.put(c);
  }
}

void get_result(Reader& r, SymbolicSum* sum) {
  sum->resize(r.count(36));
  for (SymbolicTerm& t : *sum) {
    t.light = r.get<std::uint32_t>();
    t.monomial = Monomial::from_key(r.get<std::uint64_t>());
    for (double& c : t.coefficient) c = r.get<double>();
  }
}

std::string encode_bounce(const ExchangeBounce& bounce) {
  Bytes b;
  b.put(bounce.energy);
  b.put(bounce.total);
  b.put(bounce.pruned_energy);
  b.put(bounce.terms_pruned);
  b.put(bounce.terms_over_degree);
  for (const auto* sums : {&bounce.patches, &bounce.sensors}) {
    b.put<std::uint64_t>(sums->size());
    for (const SymbolicSum& sum : *sums) put_result(b, sum);
  }
  for (const auto* totals : {&bounce.patch_totals, &bounce.sensor_totals}) {
    b.put<std::uint64_t>(totals->size());
    for (double t : *totals) b.put(t);
  }
  return std::move(b.text());
}

bool decode_bounce(const std::string& payload, std::size_t patches, std::size_t sensors,
                   ExchangeBounce* out) {
  Reader r(payload);
  ExchangeBounce bounce;
  bounce.energy = r.get<double>();
  bounce.total = r.get<double>();
  bounce.pruned_energy = r.get<double>();
  bounce.terms_pruned = r.get<std::uint64_t>();
  bounce.terms_over_degree = r.get<std::uint64_t>();
  for (auto [sums, count] : {std::pair{&bounce.patches, patches}, {&bounce.sensors, sensors}}) {
    if (r.get<std::uint64_t>() != count || !r.ok()) return false;
    sums->resize(count);
    for (SymbolicSum& sum : *sums) {
      get_result(r, &sum);
      if (!r.ok()) return false;
    }
  }
  for (auto* totals : {&bounce.patch_totals, &bounce.sensor_totals}) {
    totals->resize(r.count(8));
    for (double& t : *totals) t = r.get<double>();
  }
  if (!r.ok() || !r.at_end()) return false;
  *out = std::move(bounce);
  return true;
}

template <class T>
std::string encode(const std::vector<T>& results) {
  Bytes b;
  b.put<std::uint64_t>(results.size());
  for (const T& t : results) put_result(b, t);
  return std::move(b.text());
}

template <class T>
bool decode(const std::string& payload, std::size_t count, std::vector<T>* out) {
  Reader r(payload);
  if (r.get<std::uint64_t>() != count || !r.ok()) return false;
  std::vector<T> results(count);
  for (T& t : results) {
    get_result(r, &t);
    if (!r.ok()) return false;
  }
  if (!r.at_end()) return false;
  *out = std::move(results);
  return true;
}

std::string read_whole_file(const std::filesystem::path& path, bool* found) {
  std::ifstream in(path, std::ios::binary);
  *found = static_cast<bool>(in);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The settings keys that differ between two input descriptions, for the refusal message.
std::string differences(const nlohmann::json& kept, const nlohmann::json& given) {
  std::string out;
  auto note = [&out](const std::string& what) { out += (out.empty() ? "" : "; ") + what; };
  if (kept.value("scene_hash", "") != given.value("scene_hash", ""))
    note("the scene's files differ (hash " + kept.value("scene_hash", "?") + " kept, " +
         given.value("scene_hash", "?") + " now)");
  const nlohmann::json ks = kept.value("settings", nlohmann::json::object());
  const nlohmann::json gs = given.value("settings", nlohmann::json::object());
  for (const auto& [key, value] : gs.items())
    if (!ks.contains(key) || ks[key] != value)
      note(key + " " + (ks.contains(key) ? ks[key].dump() : "absent") + " kept, " + value.dump() +
           " now");
  for (const auto& [key, value] : ks.items())
    if (!gs.contains(key)) note(key + " " + value.dump() + " kept, absent now");
  return out.empty() ? "another checkpoint format" : out;
}

}  // namespace

std::string digest_hex(const std::string& text) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx",
                static_cast<unsigned long long>(fnv1a(text.data(), text.size())));
  return buf;
}

Checkpoint::Checkpoint(std::filesystem::path dir, std::string digest, std::size_t block)
    : dir_(std::move(dir)), digest_(std::move(digest)), block_(block) {}

Checkpoint Checkpoint::open(const std::filesystem::path& dir, const nlohmann::json& inputs,
                            bool check_marker, std::size_t block_receivers) {
  if (dir.empty()) throw InputError("--checkpoint: needs a folder");
  if (block_receivers < 1 || block_receivers > (1u << 20))
    throw InputError("--checkpoint-block: must be 1..1048576 receivers");
  const std::string digest = digest_hex(std::string(kFormat) + "\n" + inputs.dump());
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError(dir.string() + ": cannot create the checkpoint folder" +
                     (ec ? " (" + ec.message() + ")" : ""));
  Checkpoint checkpoint(dir, digest, block_receivers);
  if (!check_marker) return checkpoint;
  const std::filesystem::path marker = dir / kMarker;
  bool found = false;
  const std::string text = read_whole_file(marker, &found);
  const nlohmann::json mine = {{"format", kFormat}, {"digest", digest}, {"inputs", inputs}};
  if (!found) {
    write_file_atomically(marker, [&](std::ostream& out) { out << mine.dump(2) << '\n'; });
    return checkpoint;
  }
  const nlohmann::json kept = nlohmann::json::parse(text, nullptr, false);
  if (kept.is_discarded() || !kept.is_object())
    throw InputError(marker.string() +
                     ": not a checkpoint description (remove the folder, or "
                     "give --checkpoint another one)");
  if (kept.value("format", "") != kFormat || kept.value("digest", "") != digest)
    throw InputError(dir.string() + ": a checkpoint of other inputs (" +
                     differences(kept.value("inputs", nlohmann::json::object()), inputs) +
                     "); remove it or give --checkpoint another folder");
  return checkpoint;
}

std::filesystem::path Checkpoint::block_path(const std::string& stage, std::size_t first,
                                             std::size_t end) const {
  return dir_ / (stage + "-" + std::to_string(first) + "-" + std::to_string(end) + kBlockExtension);
}

BlockState Checkpoint::load_bytes(const std::string& stage, std::size_t first, std::size_t end,
                                  std::string* payload) const {
  if (!enabled()) return BlockState::Missing;
  bool found = false;
  const std::string text = read_whole_file(block_path(stage, first, end), &found);
  if (!found) return BlockState::Missing;
  // magic, digest, stage, first, end, payload, checksum of all before it.
  if (text.size() < sizeof kMagic + 8 || std::memcmp(text.data(), kMagic, sizeof kMagic) != 0)
    return BlockState::Damaged;
  std::uint64_t checksum = 0;
  std::memcpy(&checksum, text.data() + text.size() - 8, 8);
  if (checksum != fnv1a(text.data(), text.size() - 8)) return BlockState::Damaged;
  const std::string body = text.substr(sizeof kMagic, text.size() - 8 - sizeof kMagic);
  Reader r(body);
  if (r.get_text() != digest_ || r.get_text() != stage || r.get<std::uint64_t>() != first ||
      r.get<std::uint64_t>() != end || !r.ok())
    return BlockState::Damaged;
  *payload = r.get_text();
  return r.ok() && r.at_end() ? BlockState::Loaded : BlockState::Damaged;
}

void Checkpoint::save_bytes(const std::string& stage, std::size_t first, std::size_t end,
                            const std::string& payload) const {
  if (!enabled()) return;
  Bytes b;
  b.text().append(kMagic, sizeof kMagic);
  b.put_text(digest_);
  b.put_text(stage);
  b.put<std::uint64_t>(first);
  b.put<std::uint64_t>(end);
  b.put_text(payload);
  b.put(fnv1a(b.text().data(), b.text().size()));
  write_file_atomically(block_path(stage, first, end), [&](std::ostream& out) {
    out.write(b.text().data(), static_cast<std::streamsize>(b.text().size()));
  });
}

BlockState Checkpoint::load(const std::string& stage, std::size_t first, std::size_t end,
                            std::vector<ReceiverDirectLight>* out) const {
  std::string payload;
  const BlockState state = load_bytes(stage, first, end, &payload);
  if (state != BlockState::Loaded) return state;
  return decode(payload, end - first, out) ? BlockState::Loaded : BlockState::Damaged;
}

BlockState Checkpoint::load(const std::string& stage, std::size_t first, std::size_t end,
                            std::vector<FormFactorRow>* out) const {
  std::string payload;
  const BlockState state = load_bytes(stage, first, end, &payload);
  if (state != BlockState::Loaded) return state;
  return decode(payload, end - first, out) ? BlockState::Loaded : BlockState::Damaged;
}

BlockState Checkpoint::load(const std::string& stage, std::size_t first, std::size_t end,
                            std::size_t sensors, ExchangeBounce* out) const {
  std::string payload;
  const BlockState state = load_bytes(stage, first, end, &payload);
  if (state != BlockState::Loaded) return state;
  return decode_bounce(payload, end - first, sensors, out) ? BlockState::Loaded
                                                           : BlockState::Damaged;
}

void Checkpoint::save(const std::string& stage, std::size_t first,
                      const ExchangeBounce& bounce) const {
  if (!enabled()) return;  // no encoding either
  save_bytes(stage, first, first + bounce.patches.size(), encode_bounce(bounce));
}

void Checkpoint::save(const std::string& stage, std::size_t first,
                      const std::vector<ReceiverDirectLight>& results) const {
  save_bytes(stage, first, first + results.size(), encode(results));
}

void Checkpoint::save(const std::string& stage, std::size_t first,
                      const std::vector<FormFactorRow>& results) const {
  save_bytes(stage, first, first + results.size(), encode(results));
}

void Checkpoint::remove() const {
  if (!enabled()) return;
  std::error_code ec;
  std::vector<std::filesystem::path> ours;
  for (const auto& entry : std::filesystem::directory_iterator(dir_, ec)) {
    const std::string name = entry.path().filename().string();
    const bool block = entry.path().extension() == kBlockExtension ||
                       name.find(std::string(kBlockExtension) + ".tmp.") != std::string::npos;
    const bool marker = name == kMarker || name.rfind(std::string(kMarker) + ".tmp.", 0) == 0;
    if (block || marker) ours.push_back(entry.path());
  }
  for (const auto& path : ours) std::filesystem::remove(path, ec);
  std::filesystem::remove(dir_, ec);  // only if empty
}

}  // namespace ca
