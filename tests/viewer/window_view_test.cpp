// Through the window (docs/viewer.md "Through the window"): a perspective view from inside the
// window room shows, behind the pane, the CIE sky's luminance of each pixel's own direction,
// the ground below the horizon and the sun's disc where the sun is, all times the pane's
// transmittance. The expected values come from common/light/cie_sky.h and the pixel's ray
// as a pinhole camera defines it, not from the renderer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common/light/cie_sky.h"
#include "tests/viewer/viewer_test_support.h"
#include "viewer/headless.h"

namespace ca {
namespace {

constexpr int kWidth = 160, kHeight = 120;
constexpr double kSunNormalLx = 60000;

struct WindowView {
  Model tables;
  Camera camera;
  Daylight daylight;
  double tau = 0;
  RenderInfo info;
  std::vector<float> radiance;  // cd/m² rgb per pixel (HDR, before the display model)
};

std::uint32_t glazing_material(const Model& m) {
  for (std::uint32_t k = 0; k < m.materials.size(); ++k)
    if (m.materials[k].kind == MaterialKind::Glazing) return k;
  ADD_FAILURE() << "no glazing";
  return 0;
}

// The window room from `eye` towards `target`, the pane's transmittance `tau`.
WindowView look_out(const Vec3& eye, const Vec3& target, double fov_deg, int sky_type,
                    const Vec3& sun, double tau) {
  test::gl_context();
  HeadlessView headless(test::window_room_model().string());
  WindowView v;
  v.tables = headless.tables();
  MaterialState materials = MaterialState::defaults(v.tables);
  materials.transmittance[glazing_material(v.tables)] = tau;
  v.tau = tau;
  v.daylight.sky_type = sky_type;
  v.daylight.sun_direction = glm::normalize(sun);
  v.daylight.sun_normal_lx = kSunNormalLx;
  headless.evaluate(materials, v.daylight, EvaluationOptions{});
  ViewRequest view;
  view.eye = eye;
  view.target = target;
  view.fov_y_deg = fov_deg;
  v.camera = make_camera(v.tables, view, double(kWidth) / kHeight);
  RenderSettings settings;
  headless.renderer().render(v.camera, kWidth, kHeight, settings, &v.info);
  v.radiance = headless.renderer().read_radiance();
  return v;
}

// The ray of pixel (x, y) of a pinhole camera: unit, world frame.
Vec3 pixel_ray(const Camera& c, int x, int y) {
  const Vec3 forward = glm::normalize(c.target - c.eye);
  const Vec3 right = glm::normalize(glm::cross(forward, c.up));
  const Vec3 up = glm::cross(right, forward);
  const double t = std::tan(0.5 * c.fov_y_deg * kDegree);
  const double u = (2 * (x + 0.5) / kWidth - 1) * t * kWidth / kHeight;
  const double w = (1 - 2 * (y + 0.5) / kHeight) * t;
  return glm::normalize(forward + right * u + up * w);
}

Rgb pixel(const WindowView& v, int x, int y) {
  const float* c = &v.radiance[3 * (std::size_t(y) * kWidth + x)];
  return {c[0], c[1], c[2]};
}

// Whether the ray from the eye leaves through the opening, 5 cm clear of its edges, both at
// the pane's plane and at the façade's outer face (the model's southmost plane): it sees
// nothing of the room or the reveals.
bool clear_through_opening(const Model& m, const Vec3& eye, const Vec3& d) {
  Vec3 lo(1e300), hi(-1e300);
  double outer = 1e300;
  for (std::size_t i = 0; i < m.patch_count(); ++i) {
    for (std::uint32_t k : m.patch_vertices[i]) outer = std::min(outer, m.vertices[k].y);
    if (m.materials[m.patch_material[i]].kind != MaterialKind::Glazing) continue;
    for (std::uint32_t k : m.patch_vertices[i]) {
      lo = glm::min(lo, m.vertices[k]);
      hi = glm::max(hi, m.vertices[k]);
    }
  }
  for (double plane : {lo.y, outer}) {
    const double t = (plane - eye.y) / d.y;
    const Vec3 q = eye + d * t;
    if (!(t > 0 && q.x > lo.x + 0.05 && q.x < hi.x - 0.05 && q.z > lo.z + 0.05 &&
          q.z < hi.z - 0.05))
      return false;
  }
  return true;
}

struct OutsidePixel {
  int x, y;
  Vec3 direction;
};

std::vector<OutsidePixel> outside_pixels(const WindowView& v) {
  std::vector<OutsidePixel> out;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const Vec3 d = pixel_ray(v.camera, x, y);
      if (clear_through_opening(v.tables, v.camera.eye, d)) out.push_back({x, y, d});
    }
  return out;
}

CieSky sky_of(const WindowView& v) {
  return CieSky(v.daylight.sky_type, v.daylight.sun_direction,
                SkyScale::diffuse_horizontal_illuminance(v.daylight.diffuse_horizontal_lx),
                v.daylight.sky_tint);
}

// The sky of the view's daylight and its ground: ρ_g (E_dh + E_sun,n sin h) / π.
Rgb outside_radiance(const WindowView& v, const CieSky& sky, const Vec3& d) {
  if (d.z >= 0) return sky.luminance_rgb(d);
  const double ground_reflectance = MaterialState::defaults(v.tables).ground_reflectance;
  return Rgb::gray(ground_reflectance *
                   (v.daylight.diffuse_horizontal_lx +
                    kSunNormalLx * std::max(0.0, v.daylight.sun_direction.z)) /
                   kPi);
}

const Vec3 kEye(2.5, -2.2, 1.6);  // inside, 1.8 m from the pane, above the sill
const Vec3 kOut(2.5, -6, 1.6);    // looking out horizontally
const Vec3 kSunSouthWest(-0.4, -0.6, 0.55);

void expect_sky_and_ground(int sky_type, const Vec3& sun) {
  const WindowView v = look_out(kEye, kOut, 70, sky_type, sun, 0.8);
  const std::vector<OutsidePixel> outside = outside_pixels(v);
  ASSERT_GT(outside.size(), std::size_t(kWidth * kHeight / 10));
  const CieSky cie = sky_of(v);
  int sky = 0, ground = 0;
  for (const OutsidePixel& p : outside) {
    if (std::abs(p.direction.z) < 0.01) continue;  // the horizon runs through the pixel
    if (glm::dot(p.direction, glm::normalize(sun)) > std::cos(2 * kDegree)) continue;  // the disc
    const Rgb want = outside_radiance(v, cie, p.direction) * v.tau;
    const Rgb got = pixel(v, p.x, p.y);
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(got[c], want[c], 0.02 * want[c])
          << "sky " << sky_type << " pixel " << p.x << "," << p.y << " channel " << c;
    // What is seen there is the pane (a click picks the window).
    const std::uint32_t id = v.info.patch_ids[std::size_t(p.y) * kWidth + p.x];
    ASSERT_NE(id, RenderInfo::kNoPatch);
    ASSERT_EQ(v.tables.materials[v.tables.patch_material[id]].kind, MaterialKind::Glazing);
    (p.direction.z > 0 ? sky : ground) += 1;
  }
  EXPECT_GT(sky, 200);
  EXPECT_GT(ground, 200);
}

TEST(WindowView, SkyThroughThePaneIsTheCieLuminanceOfEachPixelsDirection) {
  expect_sky_and_ground(12, kSunSouthWest);           // clear, sun in the south-west
  expect_sky_and_ground(3, Vec3(0.3, 0.8, 0.25));     // overcast, sun behind the room
  expect_sky_and_ground(7, Vec3(-0.05, -0.95, 0.3));  // partly cloudy, sun almost ahead
}

TEST(WindowView, TransmittanceScalesWhatIsSeenThroughThePane) {
  const WindowView clear = look_out(kEye, kOut, 70, 12, kSunSouthWest, 0.8);
  const WindowView dim = look_out(kEye, kOut, 70, 12, kSunSouthWest, 0.3);
  const std::vector<OutsidePixel> outside = outside_pixels(clear);
  ASSERT_GT(outside.size(), 1000u);
  for (const OutsidePixel& p : outside) {
    const Rgb a = pixel(clear, p.x, p.y), b = pixel(dim, p.x, p.y);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(b[c], a[c] * 0.3 / 0.8, 1e-4 * a[c]);
  }
}

TEST(WindowView, SunDiscIsWhereTheSunIs) {
  // From low in the room towards the sun: the disc's pixels carry E_sun,n / Ω times τ, at the
  // sun's projection; a few degrees away only the sky.
  const Vec3 sun = glm::normalize(kSunSouthWest);
  const Vec3 eye(3.2, -3.0, 0.8);
  const WindowView v = look_out(eye, eye + sun, 20, 12, sun, 0.8);
  const auto at = v.camera.project(eye + sun * 1000.0, kWidth, kHeight);
  ASSERT_TRUE(at.has_value());
  int bx = 0, by = 0;
  double brightest = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x)
      if (pixel(v, x, y).luminance() > brightest) {
        brightest = pixel(v, x, y).luminance();
        bx = x;
        by = y;
      }
  EXPECT_LE(std::abs(bx + 0.5 - at->x), 1.0);
  EXPECT_LE(std::abs(by + 0.5 - at->y), 1.0);
  const double radius = 0.5 * 0.533 * kDegree;
  const double disc = kSunNormalLx / (2 * kPi * (1 - std::cos(radius)));
  EXPECT_NEAR(brightest, v.tau * disc, 0.02 * v.tau * disc);
  // The pixel 3° away (20° over 120 rows: 18 rows) is the sky, 5 decades darker.
  const int ay = static_cast<int>(at->y) + 18;
  ASSERT_LT(ay, kHeight);
  const Rgb sky = pixel(v, static_cast<int>(at->x), ay);
  EXPECT_LT(sky.luminance(), 1e-4 * brightest);
  EXPECT_GT(sky.luminance(), 100);
}

}  // namespace
}  // namespace ca
