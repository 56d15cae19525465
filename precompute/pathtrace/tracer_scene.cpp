#include "precompute/pathtrace/tracer_scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "common/base/error.h"

namespace ca::pathtrace {

namespace {

// 2^-19 of the scene's size: 16 float ulps of its largest shifted coordinate.
constexpr double kRelativeOffset = 1.0 / (1 << 19);

void throw_on_error(void* /*user*/, RTCError code, const char* message) {
  throw std::runtime_error("Embree error " + std::to_string(static_cast<int>(code)) + ": " +
                           (message != nullptr ? message : ""));
}

}  // namespace

TracerScene::TracerScene(const Scene& scene, int threads) {
  if (scene.mesh.triangles.empty())
    throw InputError(FileLoc{scene.scene_file.string(), 0}, "the model has no triangles to trace");
  Vec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const Mesh::Triangle& t : scene.mesh.triangles)
    for (std::uint32_t v : t.v) {
      lo = glm::min(lo, scene.mesh.positions[v]);
      hi = glm::max(hi, scene.mesh.positions[v]);
    }
  centre_ = 0.5 * (lo + hi);
  half_diagonal_ = std::max(1e-6, 0.5 * glm::length(hi - lo));
  positions_ = scene.mesh.positions;
  for (const Mesh::Triangle& t : scene.mesh.triangles) {
    const Vec3& a = positions_[t.v[0]];
    const Vec3 c = glm::cross(positions_[t.v[1]] - a, positions_[t.v[2]] - a);
    const double len = glm::length(c);
    CA_CHECK_GT(len, 0.0);  // the loader drops zero-area triangles
    triangles_.push_back(t.v);
    normal_.push_back(c / len);
    area_.push_back(0.5 * len);
    material_.push_back(t.material);
  }

  const std::string config = threads > 0 ? "threads=" + std::to_string(threads) : "";
  device_ = rtcNewDevice(config.empty() ? nullptr : config.c_str());
  if (device_ == nullptr) throw std::runtime_error("Embree: cannot create a device");
  rtcSetDeviceErrorFunction(device_, throw_on_error, nullptr);
  try {
    scene_ = rtcNewScene(device_);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          positions_.size()));
    for (std::size_t i = 0; i < positions_.size(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(positions_[i][k] - centre_[k]);
    auto* idx = static_cast<std::uint32_t*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(std::uint32_t), triangles_.size()));
    for (std::size_t i = 0; i < triangles_.size(); ++i)
      for (int k = 0; k < 3; ++k) idx[3 * i + k] = triangles_[i][static_cast<std::size_t>(k)];
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene_, geometry);  // the scene holds its own reference now
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene_);
  } catch (...) {
    release();
    throw;
  }
}

TracerScene::~TracerScene() { release(); }

void TracerScene::release() noexcept {
  if (scene_ != nullptr) rtcReleaseScene(scene_);
  if (device_ != nullptr) rtcReleaseDevice(device_);
  scene_ = nullptr;
  device_ = nullptr;
}

TracerScene::TracerScene(TracerScene&& o) noexcept
    : device_(std::exchange(o.device_, nullptr)),
      scene_(std::exchange(o.scene_, nullptr)),
      centre_(o.centre_),
      half_diagonal_(o.half_diagonal_),
      positions_(std::move(o.positions_)),
      triangles_(std::move(o.triangles_)),
      normal_(std::move(o.normal_)),
      area_(std::move(o.area_)),
      material_(std::move(o.material_)) {}

TracerScene& TracerScene::operator=(TracerScene&& o) noexcept {
  if (this != &o) {
    release();
    device_ = std::exchange(o.device_, nullptr);
    scene_ = std::exchange(o.scene_, nullptr);
    centre_ = o.centre_;
    half_diagonal_ = o.half_diagonal_;
    positions_ = std::move(o.positions_);
    triangles_ = std::move(o.triangles_);
    normal_ = std::move(o.normal_);
    area_ = std::move(o.area_);
    material_ = std::move(o.material_);
  }
  return *this;
}

std::array<Vec3, 3> TracerScene::corners(std::uint32_t t) const {
  const auto& v = triangles_[t];
  return {positions_[v[0]], positions_[v[1]], positions_[v[2]]};
}

double TracerScene::offset(const Vec3& point) const {
  return kRelativeOffset * (half_diagonal_ + glm::length(point - centre_));
}

TracerScene::Hit TracerScene::closest(const Vec3& origin, const Vec3& direction,
                                      double max_distance) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  const Vec3 o = origin - centre_;
  rh.ray.org_x = static_cast<float>(o.x);
  rh.ray.org_y = static_cast<float>(o.y);
  rh.ray.org_z = static_cast<float>(o.z);
  rh.ray.dir_x = static_cast<float>(direction.x);
  rh.ray.dir_y = static_cast<float>(direction.y);
  rh.ray.dir_z = static_cast<float>(direction.z);
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::isfinite(max_distance) ? static_cast<float>(max_distance)
                                            : std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &context, &rh);
  Hit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.triangle = rh.hit.primID;
  hit.distance = static_cast<double>(rh.ray.tfar);
  hit.front = glm::dot(direction, normal_[hit.triangle]) < 0;
  return hit;
}

}  // namespace ca::pathtrace
