#include "precompute/precompute.h"

#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <optional>
#include <ostream>
#include <unordered_map>

#include "common/base/error.h"
#include "common/base/parallel.h"
#include "common/light/sky_dome.h"
#include "precompute/checkpoint.h"
#include "precompute/direct_light.h"
#include "precompute/distribution.h"
#include "precompute/form_factors.h"
#include "precompute/mpi_exchange.h"
#include "precompute/progress.h"
#include "precompute/ray_scene.h"
#include "precompute/stop_signal.h"
#include "precompute/symbolic_exchange.h"

namespace ca {

// ---------------------------------------------------------------------------------------
// Settings

PrecomputeSettings PrecomputeSettings::preset_named(const std::string& name) {
  PrecomputeSettings s;
  s.preset = name;
  // Every preset evaluates all its bounces exactly from the transport rows: measured, that
  // is more accurate than the transfer-level symbolic bounces (docs/method.md), and it
  // makes the precompute faster and the file smaller.
  if (name == "draft") {
    s.bounces = 4;
    s.exact_bounces = 4;
    s.tolerance = 1e-3;
    s.rays = 64;
    s.sky_level = 5;
    s.transfer_level = 1;
    s.sample_points = 1;
    s.sensor_rays = 2;
  } else if (name == "default") {
    // The defaults of the struct.
  } else if (name == "final") {
    s.bounces = 12;
    s.exact_bounces = 12;
    s.tolerance = 1e-5;
    s.rays = 512;
    s.sky_level = 6;
    s.transfer_level = 3;
    s.sample_points = 4;
    s.sensor_rays = 16;
  } else {
    throw InputError("--preset: unknown preset \"" + name + "\" (draft, default, final)");
  }
  return s;
}

void PrecomputeSettings::validate() const {
  auto require = [](bool ok, const std::string& message) {
    if (!ok) throw InputError(message);
  };
  require(!patch_size || (std::isfinite(*patch_size) && *patch_size > 0),
          "--patch-size: must be a positive length in metres");
  // Symbolic bounces raise the monomial degree by one each; exact ones do not.
  require(bounces >= 0 && bounces <= 64, "--bounces: must be 0..64");
  require(bounces - std::min(exact_bounces, bounces) <= Monomial::kMaxDegree,
          "--bounces: at most " + std::to_string(Monomial::kMaxDegree) +
              " symbolic bounces beyond the exact ones (the monomial degree limit)");
  require(std::isfinite(tolerance) && tolerance >= 0 && tolerance < 1,
          "--tolerance: must be in [0, 1)");
  require(rays >= 1 && rays <= (1 << 20), "--rays: must be 1..1048576");
  require(sky_level >= 2 && sky_level <= 8, "--sky-level: must be 2..8");
  require(transfer_level >= 0 && transfer_level <= sky_level,
          "--transfer-level: must be 0..sky level (" + std::to_string(sky_level) + ")");
  require(sample_points >= 1 && sample_points <= 256, "--sample-points: must be 1..256");
  require(exact_bounces >= 0 && exact_bounces <= bounces, "--exact-bounces: must be 0..bounces");
  require(threads >= 0, "--threads: must be ≥ 0");
}

nlohmann::json PrecomputeSettings::to_json() const {
  nlohmann::json j;
  j["preset"] = preset;
  j["patch_size"] = patch_size ? nlohmann::json(*patch_size) : nlohmann::json(nullptr);
  j["bounces"] = bounces;
  j["auto_bounces"] = auto_bounces;
  j["tolerance"] = tolerance;
  j["rays"] = rays;
  j["sky_level"] = sky_level;
  j["transfer_level"] = transfer_level;
  j["sample_points"] = sample_points;
  j["cull_openings"] = cull_openings;
  j["sensor_rays"] = sensor_rays;
  j["exact_bounces"] = exact_bounces;
  j["seed"] = seed;
  return j;
}

// ---------------------------------------------------------------------------------------
// Reports and small utilities

nlohmann::json scene_report(const Scene& scene, const PatchMesh& patches) {
  std::vector<double> area(scene.materials.size(), 0.0);
  std::vector<std::uint32_t> count(scene.materials.size(), 0);
  double total = 0;
  for (const Patch& p : patches.patches) {
    area[p.material.value] += p.area;
    ++count[p.material.value];
    total += p.area;
  }
  nlohmann::json materials = nlohmann::json::object();
  for (std::size_t m = 0; m < scene.materials.size(); ++m) {
    const Material& mat = scene.materials[m];
    materials[mat.name] = {{"editable", mat.editable},
                           {"kind", to_string(mat.kind)},
                           {"area_m2", area[m]},
                           {"patches", count[m]},
                           {"patch_size_m", scene.patch_size(MaterialId(static_cast<std::uint32_t>(m)))}};
  }
  nlohmann::json sensors = nlohmann::json::array();
  for (const Sensor& s : scene.sensors) sensors.push_back(s.name);
  return {{"scene", scene.scene_file.string()},
          {"patches", patches.size()},
          {"materials", materials},
          {"area_m2", total},
          {"dropped_triangles",
           {{"total", scene.dropped.total()},
            {"zero_area", scene.dropped.zero_area},
            {"sliver", scene.dropped.sliver}}},
          {"sensors", sensors},
          {"point_lights", scene.lights.size()},
          // The scene's rooms, for the viewer (docs/file-format.md, "/provenance").
          {"rooms", nlohmann::json::parse(rooms_json(scene.rooms))}};
}

std::uint64_t peak_memory_bytes() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      std::uint64_t kb = 0;
      status >> kb;
      return kb * 1024;
    }
    std::getline(status, key);
  }
  return 0;
}

std::string scene_inputs_hash(const Scene& scene) {
  // FNV-1a over the bytes of every input file, in a fixed order.
  std::uint64_t h = 0xcbf29ce484222325ull;
  auto add_file = [&h](const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    for (std::istreambuf_iterator<char> it(in), end; it != end; ++it) {
      h ^= static_cast<unsigned char>(*it);
      h *= 0x100000001b3ull;
    }
  };
  add_file(scene.scene_file);
  add_file(scene.geometry_file);
  for (const PointLight& light : scene.lights)
    if (light.distribution) add_file(light.distribution->table().source());
  std::filesystem::path mtl = scene.geometry_file;
  mtl.replace_extension(".mtl");
  if (std::filesystem::exists(mtl)) add_file(mtl);
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

nlohmann::json run_inputs(const Scene& scene, const PrecomputeSettings& settings) {
  return {{"scene_hash", scene_inputs_hash(scene)}, {"settings", settings.to_json()}};
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// User + system seconds of this process, all its threads.
double process_cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

// Wall and CPU seconds per stage. On a shared machine the wall time includes the time other
// processes held the cores; the CPU time is the work this process did.
class StageTimer {
 public:
  void start() {
    wall_start_ = Clock::now();
    cpu_start_ = process_cpu_seconds();
  }
  void stop(const std::string& stage) {
    wall[stage + "_s"] = seconds_since(wall_start_);
    cpu[stage + "_s"] = process_cpu_seconds() - cpu_start_;
  }

  nlohmann::json wall = nlohmann::json::object();
  nlohmann::json cpu = nlohmann::json::object();

 private:
  Clock::time_point wall_start_;
  double cpu_start_ = 0;
};

// The variables of a scene: ρ of every editable diffuse/emitter material that has patches,
// τ of every editable glazing.
struct VariableTable {
  std::vector<Variable> variables;
  std::vector<int> reflectance;    // per material, -1 if fixed
  std::vector<int> transmittance;  // per material, -1 if fixed
};

VariableTable make_variables(const Scene& scene, const std::vector<std::uint32_t>& patch_count) {
  VariableTable t;
  t.reflectance.assign(scene.materials.size(), -1);
  t.transmittance.assign(scene.materials.size(), -1);
  for (std::uint32_t m = 0; m < scene.materials.size(); ++m) {
    const Material& mat = scene.materials[m];
    if (!mat.editable || patch_count[m] == 0) continue;
    if (static_cast<int>(t.variables.size()) >= Monomial::kMaxVariables)
      throw InputError(scene.scene_file.string() + ": more than " +
                       std::to_string(Monomial::kMaxVariables) +
                       " editable materials; mark some \"editable\": false");
    if (mat.kind == MaterialKind::Glazing) {
      t.transmittance[m] = static_cast<int>(t.variables.size());
      t.variables.push_back({MaterialId(m), VariableKind::Transmittance});
    } else {
      t.reflectance[m] = static_cast<int>(t.variables.size());
      t.variables.push_back({MaterialId(m), VariableKind::Reflectance});
    }
  }
  return t;
}

// Glazing crossed → its monomial in the editable τ and the product of the fixed τ.
struct GlazingFactor {
  Monomial monomial;
  double fixed = 1;
  bool representable = true;  // false: beyond the degree limit (treated as blocked)
};

GlazingFactor glazing_factor(const GlazingSymbol& symbol, const Scene& scene,
                             const VariableTable& vars) {
  GlazingFactor f;
  for (const GlazingCrossing& c : symbol.crossings()) {
    const int v = vars.transmittance[c.material.value];
    for (std::uint32_t k = 0; k < c.count; ++k) {
      if (v >= 0) {
        if (!f.monomial.times(v, &f.monomial)) f.representable = false;
      } else {
        f.fixed *= scene.materials[c.material.value].transmittance;
      }
    }
  }
  return f;
}

// Light ids before compaction: the transfer-level nodes, the ground, the emitters, the
// point lights.
struct LightLayout {
  int transfer_level = 2;
  std::uint32_t transfer_nodes = 0;
  std::uint32_t ground = 0;
  std::vector<int> emitter_of_material;  // -1 if not an emitter
  std::vector<MaterialId> emitter_materials;
  std::uint32_t first_point = 0;
  std::uint32_t total = 0;

  std::uint32_t sky(SkyNodeId transfer_node) const {
    return transfer_node.value - SkyDome::first_id(transfer_level).value;
  }
  std::uint32_t emitter(MaterialId m) const {
    return ground + 1 + static_cast<std::uint32_t>(emitter_of_material[m.value]);
  }
  LightVariable variable(std::uint32_t id) const {
    if (id < transfer_nodes) return {LightKind::SkyNode, SkyDome::first_id(transfer_level).value + id};
    if (id == ground) return {LightKind::Ground, 0};
    if (id < first_point) return {LightKind::Emitter, emitter_materials[id - ground - 1].value};
    return {LightKind::PointLight, id - first_point};
  }
};

// Irradiance scales (lux) used only to compare terms of different lights when pruning: a
// bright overcast sky, and a high sun.
constexpr double kNominalSkyLx = 1e4;
constexpr double kNominalSunLx = 1e5;

// The largest (`typical` false) or a typical value of every light, for pruning.
std::vector<double> light_scales(const LightLayout& layout, const SkyDome& dome,
                                 const Scene& scene, bool typical) {
  std::vector<double> bound(layout.total);
  for (std::uint32_t k = 0; k < layout.transfer_nodes; ++k) {
    const double omega = dome.node(SkyNodeId(SkyDome::first_id(layout.transfer_level).value + k)).solid_angle;
    // At most: a few times the mean radiance of a bright sky, plus the sun folded into this
    // node. Typically: the mean radiance, with the sun spread over the hemisphere.
    bound[k] = typical ? kNominalSkyLx / kPi + kNominalSunLx / (2 * kPi)
                       : 3 * kNominalSkyLx / kPi + kNominalSunLx / omega;
  }
  bound[layout.ground] = (kNominalSkyLx + kNominalSunLx) / kPi;
  for (std::size_t e = 0; e < layout.emitter_materials.size(); ++e)
    bound[layout.ground + 1 + e] = scene.materials[layout.emitter_materials[e].value].exitance.max_component();
  for (std::size_t l = 0; l < scene.lights.size(); ++l)
    bound[layout.first_point + l] =
        scene.lights[l].flux_lm / (4 * kPi) *
        std::max(1.0, scene.lights[l].colour.max_component()) *
        (scene.lights[l].distribution ? scene.lights[l].distribution->max_relative() : 1.0);
  return bound;
}

std::array<double, 3> gray3(double v) { return {v, v, v}; }

// Above this fraction of the light's energy bound pruned away, the equations say so: each
// term is pruned on its own, so many editable materials (light split over many monomials)
// can drop far more than the tolerance.
constexpr double kPrunedEnergyWarning = 0.01;

// Where the modelled equations lose accuracy, in words (docs/extremes.md: a clear warning).
nlohmann::json accuracy_warnings(const nlohmann::json& report, const PrecomputeSettings& settings) {
  nlohmann::json warnings = nlohmann::json::array();
  const auto over = report["terms_over_degree_limit"].get<std::uint64_t>();
  if (over > 0) {
    warnings.push_back(std::to_string(over) + " light paths needed more than " +
                       std::to_string(Monomial::kMaxDegree) +
                       " editable factors (glazing panes crossed, plus symbolic bounces) and "
                       "were dropped as if blocked; mark the glazing \"editable\": false or use "
                       "fewer symbolic bounces");
  }
  const double pruned = report["pruned_energy_fraction"].get<double>();
  if (pruned > kPrunedEnergyWarning) {
    char line[320];
    std::snprintf(line, sizeof line,
                  "pruning dropped %.1f %% of the light's energy bound (%zu monomials, tolerance "
                  "%g per term); lower --tolerance, mark materials \"editable\": false or "
                  "evaluate more bounces exactly (--exact-bounces)",
                  100 * pruned, report["monomials"].get<std::size_t>(), settings.tolerance);
    warnings.push_back(line);
  }
  return warnings;
}

std::vector<std::uint64_t> term_counts(const ReceiverEquations& eq) {
  std::vector<std::uint64_t> counts;
  for (std::size_t i = 0; i < eq.size(); ++i)
    counts.push_back(eq.term_offsets[eq.group(i, eq.bounce_groups)] - eq.term_offsets[eq.group(i, 0)]);
  return counts;
}

nlohmann::json term_statistics(std::vector<std::uint64_t> counts) {
  if (counts.empty()) return {{"min", 0}, {"median", 0}, {"max", 0}, {"total", 0}};
  std::sort(counts.begin(), counts.end());
  std::uint64_t total = 0;
  for (auto c : counts) total += c;
  return {{"min", counts.front()},
          {"median", counts[counts.size() / 2]},
          {"max", counts.back()},
          {"total", total}};
}

// This process's share of the work: a contiguous range of patches and of sensors. `comm` is
// MPI_COMM_NULL for a single process, which then makes no MPI call at all.
struct Share {
  MPI_Comm comm = MPI_COMM_NULL;
  int rank = 0;
  int ranks = 1;
  std::vector<std::uint32_t> patch_starts{0, 0};
  std::vector<std::uint32_t> sensor_starts{0, 0};
  std::vector<double> costs{0};  // per rank: estimated rays

  double cost(std::size_t r) const { return costs[r]; }
  bool distributed() const { return comm != MPI_COMM_NULL; }
  std::size_t first_patch() const { return patch_starts[static_cast<std::size_t>(rank)]; }
  std::size_t patches() const { return patch_starts[static_cast<std::size_t>(rank) + 1] - first_patch(); }
  std::size_t first_sensor() const { return sensor_starts[static_cast<std::size_t>(rank)]; }
  std::size_t sensors() const { return sensor_starts[static_cast<std::size_t>(rank) + 1] - first_sensor(); }
  std::uint64_t sum(std::uint64_t local) const { return distributed() ? sum_over_ranks(comm, local) : local; }
  template <class T>
  std::vector<T> gather(const std::vector<T>& local) const {
    return distributed() ? all_gather(comm, local) : local;
  }
};

// Book-keeping of a receiver besides its rays (bounce 0, its row, assembling), in rays: what
// a glazing patch, which casts none (rays pass through it), still costs.
constexpr double kReceiverOverheadRays = 32;

// Ranges balanced by the rays each receiver will cast (distribution.h: estimated_rays).
Share make_share(MPI_Comm comm, const Scene& scene, const PatchMesh& mesh,
                 const PrecomputeSettings& settings) {
  Share share;
  if (comm != MPI_COMM_NULL && ranks_in(comm) > 1) {
    share.comm = comm;
    share.rank = rank_in(comm);
    share.ranks = ranks_in(comm);
  }
  RayBudget budget;
  budget.sky_level = settings.sky_level;
  budget.points = settings.sample_points;
  budget.form_factor_rays = settings.rays;
  budget.point_lights = scene.lights.size();
  for (const Patch& p : mesh.patches)
    budget.emitter_patches += scene.materials[p.material.value].kind == MaterialKind::Emitter ? 1 : 0;
  std::vector<double> patch_cost, sensor_cost;
  for (const Patch& p : mesh.patches)
    patch_cost.push_back(kReceiverOverheadRays +
                         (scene.materials[p.material.value].kind == MaterialKind::Glazing
                              ? 0.0 : estimated_rays(p.normal, budget)));
  RayBudget sensor_budget = budget;
  sensor_budget.points = 1;
  sensor_budget.rays_per_point = settings.sensor_rays;
  for (const Sensor& s : scene.sensors)
    sensor_cost.push_back(kReceiverOverheadRays + estimated_rays(s.normal, sensor_budget));
  WorkSplit split = split_work(patch_cost, sensor_cost, share.ranks);
  share.patch_starts = std::move(split.patch_starts);
  share.sensor_starts = std::move(split.sensor_starts);
  share.costs = std::move(split.cost);
  return share;
}

PrecomputeResult run_pipeline(const Scene& input_scene, const PrecomputeSettings& settings,
                              std::ostream* log, MPI_Comm comm, const Checkpoint* checkpoint);

// Every rank's share, stage times (wall and CPU), peak memory and exchange volume, in rank
// order.
nlohmann::json rank_reports(const Share& share, const StageTimer& stages,
                            const MpiExchangePeers& peers, std::uint64_t rays) {
  std::vector<double> mine;
  for (const auto& [key, value] : stages.wall.items()) mine.push_back(value.get<double>());
  for (const auto& [key, value] : stages.cpu.items()) mine.push_back(value.get<double>());
  mine.push_back(peers.fetch_seconds());
  mine.push_back(peers.transfer_seconds());
  const std::vector<double> times = all_gather(share.comm, mine);
  const std::vector<std::uint64_t> counts = all_gather(
      share.comm, std::vector<std::uint64_t>{share.patches(), share.sensors(), peak_memory_bytes(),
                                             peers.remote_patches(), peers.bytes_sent(),
                                             peers.bytes_received(), rays});
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t r = 0; r < static_cast<std::size_t>(share.ranks); ++r) {
    const double* t = &times[r * mine.size()];
    nlohmann::json wall = nlohmann::json::object(), cpu = nlohmann::json::object();
    for (const auto& [key, value] : stages.wall.items()) wall[key] = *t++;
    for (const auto& [key, value] : stages.cpu.items()) cpu[key] = *t++;
    const std::uint64_t* c = &counts[7 * r];
    out.push_back({{"rank", r},
                   {"patches", c[0]},
                   {"sensors", c[1]},
                   {"estimated_rays", share.cost(r)},
                   {"rays", c[6]},
                   {"peak_memory_bytes", c[2]},
                   {"remote_patches_read", c[3]},
                   {"exchange_bytes_sent", c[4]},
                   {"exchange_bytes_received", c[5]},
                   {"exchange_fetch_seconds", t[0]},
                   {"exchange_transfer_seconds", t[1]},
                   {"stage_seconds", wall},
                   {"stage_cpu_seconds", cpu}});
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// The stages: one function each, called in order by run_pipeline. The ray stages (direct
// light, form factors) go by blocks of receivers, which the checkpoint keeps.

// What every stage reads: the scene with its patches, this process's share, where to log,
// and where the ray stages keep their blocks.
struct Pipeline {
  const Scene& scene;
  const PrecomputeSettings& settings;
  const PatchMesh& mesh;
  const Share& share;
  std::ostream* log;
  const Checkpoint& checkpoint;

  bool is_glazing(std::size_t patch) const {
    return scene.materials[mesh.patches[patch].material.value].kind == MaterialKind::Glazing;
  }
};

// Patches and area of every material.
struct MaterialCounts {
  std::vector<std::uint32_t> patches;
  std::vector<double> area;
};

MaterialCounts count_materials(const Scene& scene, const PatchMesh& mesh) {
  MaterialCounts counts{std::vector<std::uint32_t>(scene.materials.size(), 0),
                        std::vector<double>(scene.materials.size(), 0.0)};
  for (const Patch& p : mesh.patches) {
    ++counts.patches[p.material.value];
    counts.area[p.material.value] += p.area;
  }
  return counts;
}

// The tables of the model that need no light: materials, geometry, point lights, sensors and
// where the model comes from.
void describe_scene(const Pipeline& pl, const MaterialCounts& counts, const VariableTable& vars,
                    Model* model) {
  const Scene& scene = pl.scene;
  for (std::uint32_t m = 0; m < scene.materials.size(); ++m) {
    const Material& mat = scene.materials[m];
    ModelMaterial mm;
    mm.name = mat.name;
    mm.kind = mat.kind;
    mm.editable = mat.editable;
    mm.reflectance = mat.reflectance;
    mm.transmittance = mat.transmittance;
    mm.exitance = mat.exitance;
    mm.reflectance_variable = vars.reflectance[m];
    mm.transmittance_variable = vars.transmittance[m];
    mm.area_m2 = counts.area[m];
    mm.patch_count = counts.patches[m];
    model->materials.push_back(mm);
  }
  model->site = scene.site;
  model->ground_reflectance = scene.ground_reflectance;
  model->vertices = pl.mesh.vertices;
  for (const Patch& p : pl.mesh.patches) {
    model->patch_vertices.push_back(
        {p.vertices[0].value, p.vertices[1].value, p.vertices[2].value});
    model->patch_material.push_back(p.material.value);
    model->patch_area.push_back(p.area);
    model->patch_normal.push_back(p.normal);
    model->patch_centroid.push_back(p.centroid);
  }
  for (const PointLight& l : scene.lights) {
    const double lum = l.colour.luminance();
    model->point_lights.push_back(
        {l.name, l.position, l.flux_lm, lum > 0 ? l.colour / lum : Rgb(1, 1, 1)});
  }
  for (const Sensor& s : scene.sensors) model->sensors.push_back({s.name, s.position, s.normal});
  model->scene_file = scene.scene_file.string();
  model->scene_hash = scene_inputs_hash(scene);
  model->settings_json = pl.settings.to_json().dump();
}

LightLayout make_light_layout(const Scene& scene, const PrecomputeSettings& settings,
                              const MaterialCounts& counts) {
  LightLayout layout;
  layout.transfer_level = settings.transfer_level;
  layout.transfer_nodes = SkyDome::level_size(settings.transfer_level);
  layout.ground = layout.transfer_nodes;
  layout.emitter_of_material.assign(scene.materials.size(), -1);
  for (std::uint32_t m = 0; m < scene.materials.size(); ++m) {
    if (scene.materials[m].kind == MaterialKind::Emitter && counts.patches[m] > 0) {
      layout.emitter_of_material[m] = static_cast<int>(layout.emitter_materials.size());
      layout.emitter_materials.push_back(MaterialId(m));
    }
  }
  layout.first_point = layout.ground + 1 + static_cast<std::uint32_t>(layout.emitter_materials.size());
  layout.total = layout.first_point + static_cast<std::uint32_t>(scene.lights.size());
  return layout;
}

// A ray stage's results for this share's receivers.
template <class Result>
struct ReceiverResults {
  std::vector<Result> patches;  // local patch i is global patch share.first_patch() + i
  std::vector<Result> sensors;  // local sensor s is global sensor share.first_sensor() + s
  std::size_t blocks = 0;
  std::size_t blocks_kept = 0;  // taken from the checkpoint
};

// Whole receivers of one kind, global indices [first, end).
struct ReceiverBlock {
  bool sensors = false;
  std::size_t first = 0;
  std::size_t end = 0;
};

// This share's receivers in blocks whose bounds are global multiples of `size` (or the
// share's ends), so that the same receivers make the same blocks on any rank count.
std::vector<ReceiverBlock> receiver_blocks(const Share& share, std::size_t size) {
  std::vector<ReceiverBlock> blocks;
  auto split = [&](bool sensors, std::size_t first, std::size_t count) {
    for (std::size_t b = first; b < first + count;) {
      const std::size_t e = std::min(first + count, (b / size + 1) * size);
      blocks.push_back({sensors, b, e});
      b = e;
    }
  };
  split(false, share.first_patch(), share.patches());
  split(true, share.first_sensor(), share.sensors());
  return blocks;
}

// Without a checkpoint the blocks are only the chunks threads claim in turn.
constexpr std::size_t kChunkReceivers = 16;

// Runs result(i) for every receiver of the share, in blocks on threads, with a progress
// line. With a checkpoint, a kept block is read instead of computed and every computed block
// is kept the moment it is complete. A stop signal ends the stage between receivers
// (Stopped), after the blocks already complete were kept.
template <class Result>
ReceiverResults<Result> run_ray_stage(const Pipeline& pl, const std::string& stage,
                                      const std::string& title,
                                      const std::function<Result(std::size_t)>& patch_result,
                                      const std::function<Result(std::size_t)>& sensor_result) {
  const Share& share = pl.share;
  const Checkpoint& checkpoint = pl.checkpoint;
  const std::vector<ReceiverBlock> blocks =
      receiver_blocks(share, checkpoint.enabled() ? checkpoint.block_receivers() : kChunkReceivers);
  ReceiverResults<Result> out;
  out.patches.resize(share.patches());
  out.sensors.resize(share.sensors());
  out.blocks = blocks.size();
  auto results_of = [&](const ReceiverBlock& b) {
    return b.sensors
               ? out.sensors.begin() + static_cast<std::ptrdiff_t>(b.first - share.first_sensor())
               : out.patches.begin() + static_cast<std::ptrdiff_t>(b.first - share.first_patch());
  };
  auto name = [&](const ReceiverBlock& b) { return stage + (b.sensors ? "-sensors" : "-patches"); };

  std::vector<ReceiverBlock> todo;
  std::size_t receivers = 0;
  for (const ReceiverBlock& b : blocks) {
    std::vector<Result> kept;
    const BlockState state = checkpoint.load(name(b), b.first, b.end, &kept);
    if (state == BlockState::Loaded) {
      std::move(kept.begin(), kept.end(), results_of(b));
      ++out.blocks_kept;
      continue;
    }
    if (state == BlockState::Damaged && pl.log)
      *pl.log << "checkpoint: " << checkpoint.block_path(name(b), b.first, b.end).string()
              << " is damaged or of other inputs; computing it again\n";
    todo.push_back(b);
    receivers += b.end - b.first;
  }
  if (pl.log && out.blocks_kept > 0)
    *pl.log << title << ": " << out.blocks_kept << " of " << blocks.size()
            << " blocks from the checkpoint\n";

  Progress progress(title, static_cast<std::int64_t>(receivers), "receivers", pl.log);
  std::mutex mutex;
  std::size_t done = 0;
  parallel_for(todo.size(), pl.settings.threads, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      const ReceiverBlock& b = todo[k];
      const auto first = results_of(b);
      for (std::size_t i = b.first; i < b.end; ++i) {
        throw_if_stop_requested();
        first[static_cast<std::ptrdiff_t>(i - b.first)] =
            b.sensors ? sensor_result(i) : patch_result(i);
      }
      if (checkpoint.enabled())
        checkpoint.save(
            name(b), b.first,
            std::vector<Result>(first, first + static_cast<std::ptrdiff_t>(b.end - b.first)));
      std::lock_guard<std::mutex> lock(mutex);
      done += b.end - b.first;
      progress.update(static_cast<std::int64_t>(done));
    }
  });
  progress.finish();
  return out;
}

using DirectResults = ReceiverResults<ReceiverDirectLight>;
using RowResults = ReceiverResults<FormFactorRow>;

DirectResults compute_direct_light(const Pipeline& pl, const DirectLight& direct) {
  return run_ray_stage<ReceiverDirectLight>(
      pl, "direct", "direct light",
      [&](std::size_t p) {
        if (pl.is_glazing(p)) return ReceiverDirectLight{};
        return direct.compute(patch_receiver(pl.mesh, PatchId(static_cast<std::uint32_t>(p)),
                                             pl.settings.sample_points),
                              p);
      },
      [&](std::size_t g) {
        const Sensor& s = pl.scene.sensors[g];
        Receiver receiver{{s.position}, s.normal, pl.settings.sensor_rays};
        return direct.compute(receiver, (1ull << 40) + g);
      });
}

RowResults compute_form_factors(const Pipeline& pl, const RayScene& rays) {
  const PrecomputeSettings& settings = pl.settings;
  return run_ray_stage<FormFactorRow>(
      pl, "rows", "form factors",
      [&](std::size_t p) {
        if (pl.is_glazing(p)) return FormFactorRow{};
        return form_factor_row(rays, pl.mesh, PatchId(static_cast<std::uint32_t>(p)), settings.rays,
                               settings.seed);
      },
      [&](std::size_t g) {
        const Sensor& s = pl.scene.sensors[g];
        return form_factor_row_from_point(rays, s.position, s.normal, settings.rays,
                                          settings.seed ^ ((1ull << 40) + g));
      });
}

// Everything the symbolic exchange reads: bounce 0 of every receiver in the transfer
// variables, the transport rows with their glazing monomials, the reflectors and the light
// scales for pruning.
struct ExchangeInputs {
  ExchangeInput input;
  std::uint64_t unrepresentable = 0;  // terms beyond the degree limit, dropped as blocked
};

ExchangeInputs exchange_inputs(const Pipeline& pl, const Model& model, const VariableTable& vars,
                               const LightLayout& layout, const SkyDome& dome,
                               const DirectLight& direct, const DirectResults& d,
                               const RowResults& rows) {
  const Scene& scene = pl.scene;
  const PrecomputeSettings& settings = pl.settings;
  const std::size_t n_patches = pl.share.patches(), n_sensors = pl.share.sensors();
  const std::size_t p0 = pl.share.first_patch(), s0 = pl.share.first_sensor();
  ExchangeInputs out;
  ExchangeInput& ex = out.input;
  ex.patch_direct.resize(n_patches);
  ex.sensor_direct.resize(n_sensors);
  ex.patch_rows.resize(n_patches);
  ex.sensor_rows.resize(n_sensors);
  ex.patch_area.assign(model.patch_area.begin() + static_cast<std::ptrdiff_t>(p0),
                       model.patch_area.begin() + static_cast<std::ptrdiff_t>(p0 + n_patches));
  ex.light_bound = light_scales(layout, dome, scene, false);
  ex.light_typical = light_scales(layout, dome, scene, true);
  // Daylight (sky nodes, ground) is one group; each emitter and point light its own.
  ex.light_group.assign(layout.total, 0);
  for (std::uint32_t l = layout.ground + 1; l < layout.total; ++l) ex.light_group[l] = l - layout.ground;
  ex.light_groups = layout.total - layout.ground;
  for (std::size_t i = 0; i < pl.mesh.size(); ++i) {
    const std::uint32_t m = pl.mesh.patches[i].material.value;
    Reflector r;
    if (scene.materials[m].kind != MaterialKind::Glazing) {
      r.variable = vars.reflectance[m];
      r.fixed = r.variable >= 0 ? Rgb() : scene.materials[m].reflectance;
    }
    ex.reflectors.push_back(r);
  }
  const std::vector<Vec3>& g1 = direct.geometric_moments();
  std::uint64_t& unrepresentable = out.unrepresentable;

  auto bounce0 = [&](const ReceiverDirectLight& light, const Vec3& normal) {
    SymbolicSum sum;
    for (const SkyVisibility& v : light.sky) {
      const GlazingFactor f = glazing_factor(v.glazing, scene, vars);
      if (!f.representable) {
        ++unrepresentable;
        continue;
      }
      const double w = v.fraction * f.fixed;
      const SkyNode& node = dome.node(v.node);
      if (node.level >= settings.transfer_level) {
        SkyNodeId t = v.node;
        while (dome.node(t).level > settings.transfer_level) t = dome.parent(t);
        sum.push_back({layout.sky(t), f.monomial, gray3(w * std::max(0.0, glm::dot(normal, g1[v.node.value])))});
      } else {
        // A fully visible coarse node: spread over its transfer-level descendants.
        std::vector<SkyNodeId> stack{v.node};
        while (!stack.empty()) {
          const SkyNodeId n = stack.back();
          stack.pop_back();
          if (dome.node(n).level == settings.transfer_level) {
            sum.push_back({layout.sky(n), f.monomial, gray3(w * std::max(0.0, glm::dot(normal, g1[n.value])))});
          } else {
            for (SkyNodeId c : dome.children(n)) stack.push_back(c);
          }
        }
      }
    }
    for (const DirectTerm& t : light.terms) {
      const GlazingFactor f = glazing_factor(t.glazing, scene, vars);
      if (!f.representable) {
        ++unrepresentable;
        continue;
      }
      std::uint32_t source = 0;
      switch (t.source) {
        case DirectTerm::Source::Ground:
          source = layout.ground;
          break;
        case DirectTerm::Source::Emitter:
          source = layout.emitter(MaterialId(t.index));
          break;
        case DirectTerm::Source::PointLight:
          source = layout.first_point + t.index;
          break;
      }
      sum.push_back({source, f.monomial, gray3(t.coefficient * f.fixed)});
    }
    canonicalize(&sum);
    return sum;
  };
  auto transfer_row = [&](const FormFactorRow& row) {
    TransferRow transfer;
    for (const FormFactorEntry& e : row.entries) {
      const GlazingFactor f = glazing_factor(e.glazing, scene, vars);
      if (!f.representable) {
        ++unrepresentable;
        continue;
      }
      transfer.push_back({e.patch.value, f.monomial, gray3(e.value * f.fixed)});
    }
    std::sort(transfer.begin(), transfer.end(), [](const TransferEntry& a, const TransferEntry& b) {
      return a.source != b.source ? a.source < b.source : a.glazing < b.glazing;
    });
    return transfer;
  };
  for (std::size_t i = 0; i < n_patches; ++i) {
    ex.patch_direct[i] = bounce0(d.patches[i], pl.mesh.patches[p0 + i].normal);
    ex.patch_rows[i] = transfer_row(rows.patches[i]);
  }
  for (std::size_t s = 0; s < n_sensors; ++s) {
    ex.sensor_direct[s] = bounce0(d.sensors[s], scene.sensors[s0 + s].normal);
    ex.sensor_rows[s] = transfer_row(rows.sensors[s]);
  }
  return out;
}

// Every bounce exact: no symbolic bounce is stored, so only bounce 0 is formed.
bool all_bounces_exact(const PrecomputeSettings& settings) {
  return !settings.auto_bounces && settings.exact_bounces >= settings.bounces;
}

// The checkpoint's side of the exchange: bounce d of this rank's share is one block (its
// patches and sensors), kept the moment the bounce is complete (nothing without a
// checkpoint). A stop signal ends the run after a bounce.
class CheckpointBounces : public BounceKeeper {
 public:
  explicit CheckpointBounces(const Pipeline& pl) : pl_(pl) {}
  bool load(int bounce, std::size_t patches, std::size_t sensors,
            ExchangeBounce* out) const override {
    const std::size_t first = pl_.share.first_patch();
    const BlockState state =
        pl_.checkpoint.load(stage(bounce), first, first + patches, sensors, out);
    if (state == BlockState::Damaged && pl_.log)
      *pl_.log << "checkpoint: "
               << pl_.checkpoint.block_path(stage(bounce), first, first + patches).string()
               << " is damaged or of other inputs; computing it again\n";
    return state == BlockState::Loaded;
  }
  void save(int bounce, const ExchangeBounce& kept) const override {
    pl_.checkpoint.save(stage(bounce), pl_.share.first_patch(), kept);
  }
  void after_bounce() const override { throw_if_stop_requested(); }

 private:
  // "bounce-2-sensors-0-2": the sensors are part of the share, as the patches are.
  std::string stage(int bounce) const {
    return "bounce-" + std::to_string(bounce) + "-sensors-" +
           std::to_string(pl_.share.first_sensor()) + "-" +
           std::to_string(pl_.share.first_sensor() + pl_.share.sensors());
  }
  const Pipeline& pl_;
};

ExchangeResult exchange(const Pipeline& pl, const ExchangeInput& ex, MpiExchangePeers* peers) {
  const PrecomputeSettings& settings = pl.settings;
  ExchangeSettings exchange_settings;
  exchange_settings.max_bounces = settings.auto_bounces && settings.bounces == 0 ? Monomial::kMaxDegree : settings.bounces;
  if (all_bounces_exact(settings)) exchange_settings.max_bounces = 0;
  exchange_settings.auto_depth = settings.auto_bounces;
  exchange_settings.tolerance = settings.tolerance;
  exchange_settings.threads = settings.threads;
  const CheckpointBounces keeper(pl);
  return run_exchange(ex, exchange_settings, pl.log,
                      {static_cast<std::uint32_t>(pl.share.first_patch()),
                       static_cast<std::uint32_t>(pl.mesh.size()), peers, &keeper});
}

// Numbers the monomials and lights (the same on every rank) and writes the receivers'
// equations and transport rows into the model.
void assemble_equations(const Pipeline& pl, const VariableTable& vars, const LightLayout& layout,
                        const DirectResults& d, const ExchangeInput& ex,
                        const ExchangeResult& exchanged, Model* model) {
  const Scene& scene = pl.scene;
  const PrecomputeSettings& settings = pl.settings;
  const Share& share = pl.share;
  const bool all_exact = all_bounces_exact(settings);
  std::map<std::pair<int, std::uint64_t>, std::uint32_t> monomial_ids;  // (degree, key)
  std::vector<bool> light_used(layout.total, false);
  auto note_monomial = [&](Monomial m) { monomial_ids.emplace(std::make_pair(m.degree(), m.key()), 0); };
  note_monomial(Monomial());
  auto is_sky_light = [&](std::uint32_t light) { return light < layout.transfer_nodes; };
  // Terms that the file does not store: the direct sky (it is the tree) and, with the exact
  // first bounce, bounce 1 (it comes from the transport rows).
  auto stored = [&](std::size_t bounce, std::uint32_t light) {
    if (bounce == 0) return !is_sky_light(light);
    return bounce > static_cast<std::size_t>(settings.exact_bounces);
  };
  auto note_receivers = [&](const std::vector<ReceiverDirectLight>& direct,
                            const std::vector<std::vector<SymbolicSum>>& bounces,
                            const std::vector<TransferRow>& rows) {
    for (const ReceiverDirectLight& r : direct)
      for (const SkyVisibility& v : r.sky)
        note_monomial(glazing_factor(v.glazing, scene, vars).monomial);
    for (const auto& b : bounces)
      for (std::size_t k = 0; k < b.size(); ++k)
        for (const SymbolicTerm& t : b[k]) {
          if (!stored(k, t.light)) continue;
          note_monomial(t.monomial);
          light_used[t.light] = true;
        }
    for (const TransferRow& row : rows)
      for (const TransferEntry& e : row) note_monomial(e.glazing);
  };
  note_receivers(d.patches, exchanged.patches, ex.patch_rows);
  note_receivers(d.sensors, exchanged.sensors, ex.sensor_rows);
  if (share.distributed()) {
    // The numbering is global: every rank takes the union of all ranks' keys.
    std::vector<std::uint64_t> keys;
    for (const auto& [key, id] : monomial_ids) keys.push_back(key.second);
    for (std::uint64_t key : all_gather(share.comm, keys))
      note_monomial(Monomial::from_key(key));
    std::vector<std::uint8_t> used(light_used.begin(), light_used.end());
    max_over_ranks(share.comm, &used);
    for (std::size_t l = 0; l < used.size(); ++l) light_used[l] = used[l] != 0;
  }

  Equations& eq = model->equations;
  eq.sky_leaf_level = settings.sky_level;
  eq.transfer_level = settings.transfer_level;
  eq.exact_bounces = all_exact ? settings.bounces : std::min(settings.exact_bounces, exchanged.stats.bounces);
  eq.variables = vars.variables;
  std::unordered_map<std::uint64_t, std::uint32_t> monomial_index;
  for (auto& [key, id] : monomial_ids) {
    id = static_cast<std::uint32_t>(eq.monomials.size());
    monomial_index[key.second] = id;
    eq.monomials.push_back(Monomial::from_key(key.second));
  }
  std::vector<std::uint32_t> light_index(layout.total, 0);
  for (std::uint32_t l = 0; l < layout.total; ++l) {
    if (!light_used[l]) continue;
    light_index[l] = static_cast<std::uint32_t>(eq.lights.size());
    eq.lights.push_back(layout.variable(l));
  }

  const int groups = all_exact ? settings.bounces + 1 : exchanged.stats.bounces + 1;
  auto assemble = [&](const std::vector<ReceiverDirectLight>& direct,
                      const std::vector<std::vector<SymbolicSum>>& bounces,
                      const std::vector<TransferRow>& rows, ReceiverEquations* out,
                      TransportRows* transport) {
    out->bounce_groups = groups;
    out->sky_offsets = {0};
    out->term_offsets = {0};
    for (std::size_t i = 0; i < direct.size(); ++i) {
      for (const SkyVisibility& v : direct[i].sky) {
        const GlazingFactor f = glazing_factor(v.glazing, scene, vars);
        if (!f.representable) continue;
        out->sky_entries.push_back({v.node, monomial_index.at(f.monomial.key()),
                                    static_cast<float>(v.fraction * f.fixed)});
      }
      out->sky_offsets.push_back(out->sky_entries.size());
      for (int k = 0; k < groups; ++k) {
        if (static_cast<std::size_t>(k) >= bounces[i].size()) {  // exact bounces not formed
          out->term_offsets.push_back(out->terms.size());
          continue;
        }
        for (const SymbolicTerm& t : bounces[i][static_cast<std::size_t>(k)]) {
          if (!stored(static_cast<std::size_t>(k), t.light)) continue;
          out->terms.push_back({light_index[t.light], monomial_index.at(t.monomial.key()),
                                {static_cast<float>(t.coefficient[0]),
                                 static_cast<float>(t.coefficient[1]),
                                 static_cast<float>(t.coefficient[2])}});
        }
        out->term_offsets.push_back(out->terms.size());
      }
      for (const TransferEntry& e : rows[i])
        transport->entries.push_back({e.source, monomial_index.at(e.glazing.key()),
                                      {static_cast<float>(e.factor[0]), static_cast<float>(e.factor[1]),
                                       static_cast<float>(e.factor[2])}});
      transport->offsets.push_back(transport->entries.size());
    }
  };
  assemble(d.patches, exchanged.patches, ex.patch_rows, &eq.patches, &model->patch_transport);
  assemble(d.sensors, exchanged.sensors, ex.sensor_rows, &eq.sensors, &model->sensor_transport);
}

// The light, term, ray and time keys of the report (docs/extremes.md), on top of the scene
// report already there; with ranks, every rank's numbers too.
void report_results(const Pipeline& pl, const LightLayout& layout, const DirectLight& direct,
                    const DirectResults& d, const RowResults& rows, const ExchangeResult& exchanged,
                    std::uint64_t unrepresentable, const StageTimer& stages,
                    const MpiExchangePeers* peers, PrecomputeResult* result) {
  const Scene& scene = pl.scene;
  const PrecomputeSettings& settings = pl.settings;
  const Share& share = pl.share;
  const Equations& eq = result->model.equations;
  const FormFactorSummary ff = summarize(rows.patches);
  std::uint64_t direct_rays = 0, culled_rays = 0, unoccluded_rays = 0;
  // Receivers and the rays they cast by how their sky was found (where the time goes).
  std::array<std::uint64_t, 4> path_receivers{}, path_rays{};
  for (const auto* receivers : {&d.patches, &d.sensors})
    for (const ReceiverDirectLight& r : *receivers) {
      direct_rays += r.rays;
      culled_rays += r.rays_culled;
      unoccluded_rays += r.rays_unoccluded;
      ++path_receivers[static_cast<int>(r.path)];
      path_rays[static_cast<int>(r.path)] += r.rays;
    }
  const std::uint64_t local_rays = direct_rays + ff.rays;
  direct_rays = share.sum(direct_rays);
  culled_rays = share.sum(culled_rays);
  unoccluded_rays = share.sum(unoccluded_rays);
  unrepresentable = share.sum(unrepresentable);
  std::uint32_t sky_lights = 0;
  for (const LightVariable& l : eq.lights) sky_lights += l.kind == LightKind::SkyNode ? 1 : 0;
  nlohmann::json variables = nlohmann::json::array();
  for (const Variable& v : eq.variables)
    variables.push_back({{"material", scene.materials[v.material.value].name},
                         {"kind", v.kind == VariableKind::Reflectance ? "reflectance" : "transmittance"}});
  nlohmann::json& report = result->report;
  report["settings"] = settings.to_json();
  report["variables"] = variables;
  report["monomials"] = eq.monomials.size();
  report["lights"] = {{"total", eq.lights.size()},
                      {"sky_nodes", sky_lights},
                      {"sky_nodes_possible", layout.transfer_nodes},
                      {"emitters", layout.emitter_materials.size()},
                      {"point_lights", scene.lights.size()}};
  report["terms_per_patch"] = term_statistics(share.gather(term_counts(eq.patches)));
  report["terms_per_sensor"] = term_statistics(share.gather(term_counts(eq.sensors)));
  report["sky_entries"] = share.sum(eq.patches.sky_entries.size() + eq.sensors.sky_entries.size());
  report["bounces"] = eq.patches.bounce_groups - 1;
  report["exact_bounces"] = eq.exact_bounces;
  report["bounce_energy"] = exchanged.stats.bounce_energy;
  report["pruned_energy_fraction"] = exchanged.stats.pruned_fraction;
  report["terms_pruned"] = exchanged.stats.terms_pruned;
  report["terms_over_degree_limit"] = exchanged.stats.terms_over_degree + unrepresentable;
  report["warnings"] = accuracy_warnings(report, settings);
  const Openings& openings = direct.culling().openings();
  report["openings"] = {{"culling", direct.culling().enabled()},
                        {"panes", openings.panes},
                        {"spheres", openings.openings.size()},
                        {"holes", openings.holes},
                        {"boundary_edges", openings.boundary_edges}};
  nlohmann::json paths;
  const char* path_names[4] = {nullptr, "traced", "culled", "open"};
  for (int k = 1; k < 4; ++k)
    paths[path_names[k]] = {{"receivers", share.sum(path_receivers[k])},
                            {"rays", share.sum(path_rays[k])}};
  report["direct_receivers"] = paths;
  report["rays"] = {{"direct", direct_rays},
                    {"direct_culled", culled_rays},
                    {"direct_unoccluded", unoccluded_rays},
                    {"form_factor", share.sum(ff.rays)},
                    {"back_hits", share.sum(ff.back_hits)},
                    {"patches_with_back_hits", share.sum(ff.patches_with_back_hits)}};
  if (pl.checkpoint.enabled())
    report["checkpoint"] = {{"folder", pl.checkpoint.dir().string()},
                            {"blocks", share.sum(d.blocks + rows.blocks)},
                            {"blocks_kept", share.sum(d.blocks_kept + rows.blocks_kept)}};
  report["stage_seconds"] = stages.wall;
  report["stage_cpu_seconds"] = stages.cpu;
  report["peak_memory_bytes"] = peak_memory_bytes();
  Model& model = result->model;
  if (share.distributed()) {
    report["ranks"] = rank_reports(share, stages, *peers, local_rays);
    report["peak_memory_bytes"] = max_over_ranks(share.comm, peak_memory_bytes());
    // The file holds one report: rank 0's, with every rank's numbers in "ranks".
    model.report_json = broadcast(share.comm, report.dump(2));
    report = nlohmann::json::parse(model.report_json);
    return;
  }
  model.report_json = report.dump(2);
}

}  // namespace

// ---------------------------------------------------------------------------------------
// The pipeline

PrecomputeResult run_precompute(const Scene& scene, const PrecomputeSettings& settings,
                                std::ostream* log, const Checkpoint* checkpoint) {
  return run_pipeline(scene, settings, log, MPI_COMM_NULL, checkpoint);
}

PrecomputeResult run_precompute(const Scene& scene, const PrecomputeSettings& settings,
                                std::ostream* log, MPI_Comm comm, const Checkpoint* checkpoint) {
  return run_pipeline(scene, settings, rank_in(comm) == 0 ? log : nullptr, comm, checkpoint);
}

namespace {

PrecomputeResult run_pipeline(const Scene& input_scene, const PrecomputeSettings& settings,
                              std::ostream* log, MPI_Comm comm, const Checkpoint* checkpoint) {
  settings.validate();
  const Checkpoint none;
  StageTimer stages;
  stages.start();
  Scene scene = input_scene;
  if (settings.patch_size) scene.patches.size = *settings.patch_size;
  const PatchMesh mesh = make_patches(scene);
  stages.stop("patches");
  if (log) *log << "patches: " << mesh.size() << "\n";
  const Share share = make_share(comm, scene, mesh, settings);
  if (log && share.distributed())
    *log << "ranks: " << share.ranks << " (progress is rank 0's share: " << share.patches()
         << " patches, " << share.sensors() << " sensors)\n";
  const Pipeline pl{scene, settings, mesh, share, log, checkpoint ? *checkpoint : none};

  PrecomputeResult result;
  result.report = scene_report(scene, mesh);
  const MaterialCounts counts = count_materials(scene, mesh);
  const VariableTable vars = make_variables(scene, counts.patches);
  describe_scene(pl, counts, vars, &result.model);
  const SkyDome dome(settings.sky_level);
  const LightLayout layout = make_light_layout(scene, settings, counts);

  stages.start();
  const RayDevice device;
  const RayScene rays(device, mesh, [&](MaterialId m) {
    return scene.materials[m.value].kind == MaterialKind::Glazing;
  });
  std::vector<PointLightSource> point_sources;
  for (const PointLight& l : scene.lights) point_sources.push_back({l.position, l.distribution});
  DirectLightSettings direct_settings;
  direct_settings.seed = settings.seed;
  direct_settings.cull_openings = settings.cull_openings;
  const DirectLight direct(
      rays, mesh, dome, point_sources,
      [&](PatchId p) {
        const MaterialId m = mesh[p].material;
        return scene.materials[m.value].kind == MaterialKind::Emitter ? m : MaterialId::invalid();
      },
      direct_settings);
  stages.stop("ray_scene");

  stages.start();
  const DirectResults direct_light = compute_direct_light(pl, direct);
  stages.stop("direct_light");
  stages.start();
  const RowResults rows = compute_form_factors(pl, rays);
  stages.stop("form_factors");
  // A stop signal now ends the run before the exchange; the exchange keeps each bounce and
  // stops after one; past it nothing is kept and the run goes on to the file.
  throw_if_stop_requested();

  stages.start();
  ExchangeInputs inputs =
      exchange_inputs(pl, result.model, vars, layout, dome, direct, direct_light, rows);
  stages.stop("bounce0");

  // Ranks meet first: the time a rank waits for the slowest one to finish its rays is
  // reported as its own stage, not as exchange time.
  stages.start();
  if (share.distributed()) MPI_Barrier(share.comm);
  stages.stop("wait_for_ranks");
  stages.start();
  std::optional<MpiExchangePeers> peers;
  if (share.distributed()) peers.emplace(share.comm, share.patch_starts);
  const ExchangeResult exchanged = exchange(pl, inputs.input, peers ? &*peers : nullptr);
  stages.stop("exchange");

  stages.start();
  assemble_equations(pl, vars, layout, direct_light, inputs.input, exchanged, &result.model);
  stages.stop("assemble");

  report_results(pl, layout, direct, direct_light, rows, exchanged, inputs.unrepresentable, stages,
                 peers ? &*peers : nullptr, &result);
  return result;
}

}  // namespace

}  // namespace ca
