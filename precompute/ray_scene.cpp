#include "precompute/ray_scene.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "common/base/error.h"

namespace ca {

namespace {

// 2^-20: 8 float ulps (2^-23) of the largest magnitude in the shifted scene.
constexpr double kRelativeRayEpsilon = 1.0 / (1 << 20);
// Re-tracing past a pane starts this many eps beyond it, so that the neighbouring triangle
// of the same pane, hit at the same t up to rounding, is not counted as a second crossing.
constexpr double kGlazingSkipEpsilons = 4.0;
// A shadow ray stops this many eps before its target. Embree's float hit distance on the
// target's own triangle was measured up to 0.7 eps short of the exact one (a unit lamp in a
// 11 m box): one eps is not enough, and the ray must be measured from its offset origin.
constexpr double kShadowEndEpsilons = 4.0;

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "no error";
    case RTC_ERROR_UNKNOWN:
      return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "unrecognised error code";
}

// Registered on every device: Embree calls it from inside the failing API call, and the
// exception leaves that call (Embree's API functions are C++ built with exceptions).
void throw_embree_error(void* /*user*/, RTCError code, const char* message) {
  throw EmbreeError(std::string("Embree: ") + error_name(code) + ": " +
                    (message != nullptr ? message : ""));
}

struct GeometryRelease {
  void operator()(RTCGeometry geometry) const { rtcReleaseGeometry(geometry); }
};
using GeometryPtr = std::unique_ptr<RTCGeometryTy, GeometryRelease>;

struct Bounds {
  Vec3 lo{std::numeric_limits<double>::infinity()};
  Vec3 hi{-std::numeric_limits<double>::infinity()};
};

Bounds bounds_of(const std::vector<Vec3>& points) {
  Bounds b;
  for (const Vec3& p : points) {
    b.lo = glm::min(b.lo, p);
    b.hi = glm::max(b.hi, p);
  }
  return b;
}

glm::vec3 to_float(const Vec3& v) { return glm::vec3(v); }

}  // namespace

// --- RayDevice ---

RayDevice::RayDevice(const std::string& config)
    : device_(rtcNewDevice(config.empty() ? nullptr : config.c_str())) {
  if (device_ == nullptr) {
    throw EmbreeError(std::string("Embree: cannot create a device (config \"") + config +
                      "\"): " + error_name(rtcGetDeviceError(nullptr)));
  }
  rtcSetDeviceErrorFunction(device_, throw_embree_error, nullptr);
}

RayDevice::~RayDevice() {
  if (device_ != nullptr) rtcReleaseDevice(device_);
}

RayDevice::RayDevice(RayDevice&& other) noexcept : device_(other.device_) {
  other.device_ = nullptr;
}

RayDevice& RayDevice::operator=(RayDevice&& other) noexcept {
  if (this != &other) {
    if (device_ != nullptr) rtcReleaseDevice(device_);
    device_ = other.device_;
    other.device_ = nullptr;
  }
  return *this;
}

void RayDevice::check(const char* what) const {
  const RTCError code = rtcGetDeviceError(device_);
  if (code != RTC_ERROR_NONE) {
    throw EmbreeError(std::string("Embree: ") + what + ": " + error_name(code));
  }
}

// --- SceneHandle ---

SceneHandle::SceneHandle(const RayDevice& device) {
  CA_CHECK(device.get() != nullptr);
  scene_ = rtcNewScene(device.get());
  device_ = device.get();
  rtcRetainDevice(device_);
}

SceneHandle::~SceneHandle() { reset(); }

SceneHandle::SceneHandle(SceneHandle&& other) noexcept
    : scene_(other.scene_), device_(other.device_) {
  other.scene_ = nullptr;
  other.device_ = nullptr;
}

SceneHandle& SceneHandle::operator=(SceneHandle&& other) noexcept {
  if (this != &other) {
    reset();
    scene_ = other.scene_;
    device_ = other.device_;
    other.scene_ = nullptr;
    other.device_ = nullptr;
  }
  return *this;
}

void SceneHandle::reset() noexcept {
  if (scene_ != nullptr) rtcReleaseScene(scene_);
  if (device_ != nullptr) rtcReleaseDevice(device_);
  scene_ = nullptr;
  device_ = nullptr;
}

// --- GlazingSymbol ---

void GlazingSymbol::add(MaterialId material, std::uint32_t times) {
  CA_CHECK(material.valid());
  if (times == 0) return;
  auto it = std::lower_bound(crossings_.begin(), crossings_.end(), material,
                             [](const GlazingCrossing& c, MaterialId m) { return c.material < m; });
  if (it != crossings_.end() && it->material == material) {
    it->count += times;
  } else {
    crossings_.insert(it, GlazingCrossing{material, times});
  }
}

std::uint32_t GlazingSymbol::total_crossings() const {
  std::uint32_t total = 0;
  for (const GlazingCrossing& c : crossings_) total += c.count;
  return total;
}

std::uint32_t GlazingSymbol::crossings_of(MaterialId material) const {
  for (const GlazingCrossing& c : crossings_) {
    if (c.material == material) return c.count;
  }
  return 0;
}

double GlazingSymbol::evaluate(const std::function<double(MaterialId)>& transmittance) const {
  double product = 1;
  for (const GlazingCrossing& c : crossings_) {
    product *= std::pow(transmittance(c.material), static_cast<double>(c.count));
  }
  return product;
}

// --- RayScene ---

RayScene::RayScene(const RayDevice& device, const PatchMesh& mesh)
    : RayScene(device, mesh, [](MaterialId) { return false; }) {}

RayScene::RayScene(const RayDevice& device, const PatchMesh& mesh,
                   const std::function<bool(MaterialId)>& is_glazing)
    : scene_(device) {
  CA_CHECK_LT(mesh.patches.size(), static_cast<std::size_t>(RTC_INVALID_GEOMETRY_ID));
  const Bounds box = bounds_of(mesh.vertices);
  if (!mesh.vertices.empty()) {
    origin_ = 0.5 * (box.lo + box.hi);
    extent_ = 0.5 * glm::length(box.hi - box.lo);
  }
  extent_ = std::max(extent_, 1e-6);

  normals_.reserve(mesh.patches.size());
  glazing_.reserve(mesh.patches.size());
  for (const Patch& p : mesh.patches) {
    normals_.push_back(p.normal);
    glazing_.push_back(is_glazing(p.material) ? p.material : MaterialId::invalid());
  }

  RTCScene scene = scene_.get();
  if (!mesh.patches.empty()) {
    GeometryPtr geometry(rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_TRIANGLE));
    auto* vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), mesh.vertices.size()));
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
      const glm::vec3 local = to_float(mesh.vertices[v] - origin_);
      vertices[3 * v + 0] = local.x;
      vertices[3 * v + 1] = local.y;
      vertices[3 * v + 2] = local.z;
    }
    auto* indices = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), mesh.patches.size()));
    for (std::size_t i = 0; i < mesh.patches.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        const VertexId v = mesh.patches[i].vertices[k];
        CA_CHECK_LT(v.value, mesh.vertices.size());
        indices[3 * i + k] = v.value;
      }
    }
    rtcCommitGeometry(geometry.get());
    const unsigned id = rtcAttachGeometry(scene, geometry.get());
    CA_CHECK_EQ(id, 0u);  // the only geometry: hit.geomID needs no table
  }
  // Robust traversal is watertight on shared edges: no leaks between neighbouring patches.
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  rtcCommitScene(scene);
  device.check("building the ray scene");
}

double RayScene::ray_epsilon(const Vec3& point) const {
  return kRelativeRayEpsilon * (extent_ + glm::length(point - origin_));
}

Ray RayScene::spawn_ray(const Vec3& point, const Vec3& normal, const Vec3& direction) const {
  const double side = glm::dot(direction, normal) >= 0 ? 1.0 : -1.0;
  Ray ray;
  ray.origin = point + (side * ray_epsilon(point)) * normal;
  ray.direction = direction;
  return ray;
}

Ray RayScene::shadow_ray(const Vec3& point, const Vec3& normal, const Vec3& target) const {
  Ray ray = spawn_ray(point, normal, glm::normalize(target - point));
  const Vec3 span = target - ray.origin;
  const double length = glm::length(span);
  CA_CHECK_GT(length, 0.0);
  ray.direction = span / length;
  ray.tfar = std::max(0.0, length - kShadowEndEpsilons * ray_epsilon(target));
  return ray;
}

RayHit RayScene::closest_hit(const Ray& ray) const {
  CA_CHECK(std::abs(glm::dot(ray.direction, ray.direction) - 1) < 1e-6);
  const glm::vec3 org = to_float(ray.origin - origin_);
  const glm::vec3 dir = to_float(ray.direction);
  RTCRayHit rh{};
  rh.ray.org_x = org.x;
  rh.ray.org_y = org.y;
  rh.ray.org_z = org.z;
  rh.ray.dir_x = dir.x;
  rh.ray.dir_y = dir.y;
  rh.ray.dir_z = dir.z;
  rh.ray.tnear = static_cast<float>(ray.tnear);
  rh.ray.tfar = static_cast<float>(ray.tfar);
  rh.ray.mask = ~0u;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcIntersect1(scene_.get(), &context, &rh);

  RayHit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.patch = PatchId(rh.hit.primID);
  hit.distance = rh.ray.tfar;
  // The double patch normal, not Embree's Ng: it does not depend on Embree's winding rule.
  hit.front = glm::dot(ray.direction, normals_[rh.hit.primID]) < 0;
  return hit;
}

bool RayScene::occluded(const Ray& ray) const {
  CA_CHECK(std::abs(glm::dot(ray.direction, ray.direction) - 1) < 1e-6);
  const glm::vec3 org = to_float(ray.origin - origin_);
  const glm::vec3 dir = to_float(ray.direction);
  RTCRay r{};
  r.org_x = org.x;
  r.org_y = org.y;
  r.org_z = org.z;
  r.dir_x = dir.x;
  r.dir_y = dir.y;
  r.dir_z = dir.z;
  r.tnear = static_cast<float>(ray.tnear);
  r.tfar = static_cast<float>(ray.tfar);
  r.mask = ~0u;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcOccluded1(scene_.get(), &context, &r);
  // Embree marks an occluded ray by setting tfar to -inf.
  return r.tfar < 0;
}

TracedRay RayScene::trace_through_glazing(const Ray& ray) const {
  TracedRay traced;
  Ray segment = ray;
  PatchId last_pane = PatchId::invalid();
  // Each pass moves tnear forward past one glazing triangle, so the loop ends after at
  // most one pass per patch.
  for (std::size_t pass = 0; pass <= size(); ++pass) {
    const RayHit hit = closest_hit(segment);
    if (hit.escaped() || !is_glazing(hit.patch)) {
      traced.hit = hit;
      return traced;
    }
    // The same triangle again, within rounding of the last crossing: not a second pane.
    if (hit.patch != last_pane) traced.glazing.add(glazing_material(hit.patch));
    last_pane = hit.patch;
    const Vec3 at = ray.origin + hit.distance * ray.direction;
    segment.tnear = hit.distance + kGlazingSkipEpsilons * ray_epsilon(at);
  }
  throw InternalError("trace_through_glazing: more glazing crossings than patches");
}

std::vector<TracedRay> RayScene::trace_batch(std::span<const Ray> rays, int threads) const {
  std::vector<TracedRay> out(rays.size());
  parallel_for(rays.size(), threads, 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) out[i] = trace_through_glazing(rays[i]);
  });
  return out;
}

// --- parallel_for ---

}  // namespace ca
