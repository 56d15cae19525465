// The picture a designer sees, on the window room: the perceived display model draws the
// white wall light and near neutral, from what the camera sees only; the HDR output is the
// radiance before any display mapping.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common/colour/colour.h"
#include "common/file/hdr_image.h"
#include "common/scene/scene.h"
#include "precompute/precompute.h"
#include "tests/viewer/viewer_test_support.h"
#include "viewer/headless.h"
#include "viewer/screenshot.h"

namespace ca {
namespace {

constexpr int kWidth = 160, kHeight = 100;

// The view of the issue that found the brown wall: from beside the window, looking at the
// back (north) wall, on the March equinox at 11:00 under a CIE 12 sky.
ScreenshotRequest back_wall_view(const std::string& file) {
  ScreenshotRequest r;
  r.file = file;
  r.width = kWidth;
  r.height = kHeight;
  r.view.eye = Vec3(2.5, -3.6, 1.4);
  r.view.target = Vec3(2.5, 0, 1.4);
  r.eval.sky = 12;
  r.eval.date = "2026-03-21";
  r.eval.time = "11:00";
  return r;
}

struct WallPixels {
  std::vector<Lab> lab;            // displayed, per back-wall pixel (row-major order)
  std::vector<std::size_t> index;  // which pixel
  DisplayMapping display;
};

// The displayed colour of every pixel that shows the back wall (material "wall", facing the
// camera; with `any_wall`, every pixel of material "wall").
WallPixels back_wall(const ScreenshotRequest& r, DisplayMode mode = DisplayMode::Perceived,
                     bool any_wall = false) {
  HeadlessView headless(r.file);
  headless.evaluate(r.eval);
  const Model& m = headless.tables();
  const Camera camera = make_camera(m, r.view, double(r.width) / r.height);
  RenderSettings settings = r.render;
  settings.display = mode;
  RenderInfo info;
  const Image image = headless.renderer().render(camera, r.width, r.height, settings, &info);
  const Vec3 forward = glm::normalize(camera.target - camera.eye);
  WallPixels out;
  out.display = info.display;
  for (std::size_t i = 0; i < info.patch_ids.size(); ++i) {
    const std::uint32_t p = info.patch_ids[i];
    if (p == RenderInfo::kNoPatch || m.materials[m.patch_material[p]].name != "wall") continue;
    if (!any_wall && glm::dot(m.patch_normal[p], forward) > -0.9) continue;
    const std::uint8_t* c = &image.rgba[4 * i];
    out.lab.push_back(linear_to_lab(linear_from_srgb8({c[0], c[1], c[2]})));
    out.index.push_back(i);
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The window room without its façade (the outside face of the south wall), precomputed as
// the tests' model is.
const std::filesystem::path& window_room_without_facade() {
  static const std::filesystem::path path = [] {
    Scene scene =
        load_scene(std::filesystem::path(CA_SOURCE_DIR) / "examples/window-room/scene.json");
    const std::optional<MaterialId> facade = scene.find_material("facade");
    EXPECT_TRUE(facade.has_value());
    const std::size_t before = scene.mesh.triangles.size();
    std::erase_if(scene.mesh.triangles,
                  [&](const Mesh::Triangle& t) { return t.material == *facade; });
    EXPECT_LT(scene.mesh.triangles.size(), before);
    return test::precomputed_test_model(scene, "viewer-test-window-room-no-facade.h5");
  }();
  return path;
}

TEST(PerceivedView, WhiteBackWallIsDrawnLightAndNeutral) {
  test::gl_context();
  const WallPixels wall = back_wall(back_wall_view(test::window_room_model().string()));
  ASSERT_GT(wall.lab.size(), std::size_t(kWidth * kHeight / 10));
  std::vector<double> l, c;
  for (const Lab& x : wall.lab) {
    l.push_back(x.l);
    c.push_back(std::hypot(x.a, x.b));
  }
  EXPECT_GE(median(l), 65) << wall.display.describe();
  EXPECT_LE(median(c), 10) << wall.display.describe();
  // Most of the wall, not just its middle.
  const auto light = std::count_if(l.begin(), l.end(), [](double v) { return v >= 65; });
  EXPECT_GE(double(light), 0.9 * double(l.size()));
}

// Every "wall" pixel of the view from the back of the room towards the window, the sky and
// the outside in view through the pane.
void expect_light_walls_with_the_window_in_view(int sky, double diffuse_lx) {
  ScreenshotRequest r = back_wall_view(test::window_room_model().string());
  r.view.eye = Vec3(2.5, -0.4, 1.5);
  r.view.target = Vec3(2.5, -4, 1.5);
  r.view.fov_y_deg = 75;
  r.eval.sky = sky;
  r.eval.diffuse_illuminance = diffuse_lx;
  const WallPixels walls = back_wall(r, DisplayMode::Perceived, true);
  ASSERT_GT(walls.lab.size(), std::size_t(kWidth * kHeight / 4));
  std::vector<double> l, c;
  for (const Lab& x : walls.lab) {
    l.push_back(x.l);
    c.push_back(std::hypot(x.a, x.b));
  }
  const std::string what = "sky " + std::to_string(sky) + ": " + walls.display.describe();
  EXPECT_GE(median(l), 65) << what;
  EXPECT_LE(median(c), 10) << what;
  const auto light = std::count_if(l.begin(), l.end(), [](double v) { return v >= 65; });
  EXPECT_GE(double(light), 0.9 * double(l.size())) << what;
}

TEST(PerceivedView, WhiteWallsStayLightWithTheWindowInView) {
  // What is seen through glazing does not adapt the eye (docs/viewer.md "Through the
  // window"): the white walls around a window keep the back wall's target, under the sunny
  // sky of the back-wall view and under a dull overcast one.
  test::gl_context();
  expect_light_walls_with_the_window_in_view(12, 10000);
  expect_light_walls_with_the_window_in_view(1, 3000);
}

TEST(PerceivedView, PhotographicDisplayOfTheSameViewIsDarker) {
  // The old display (kept as an option) is what the issue saw: a dark wall.
  test::gl_context();
  const ScreenshotRequest r = back_wall_view(test::window_room_model().string());
  const WallPixels perceived = back_wall(r), photographic = back_wall(r, DisplayMode::Photographic);
  ASSERT_EQ(perceived.lab.size(), photographic.lab.size());
  std::vector<double> lp, lf;
  for (std::size_t i = 0; i < perceived.lab.size(); ++i) {
    lp.push_back(perceived.lab[i].l);
    lf.push_back(photographic.lab[i].l);
  }
  EXPECT_GT(median(lp), median(lf) + 10);
}

TEST(PerceivedView, WhatTheCameraCannotSeeDoesNotChangeThePixels) {
  // Without the façade (half the model's area, sunlit, behind the camera) the back wall is
  // drawn the same within CIEDE2000 2.
  test::gl_context();
  const WallPixels with = back_wall(back_wall_view(test::window_room_model().string()));
  const WallPixels without = back_wall(back_wall_view(window_room_without_facade().string()));
  std::vector<double> de;
  std::size_t j = 0;
  for (std::size_t i = 0; i < with.lab.size(); ++i) {
    while (j < without.index.size() && without.index[j] < with.index[i]) ++j;
    if (j < without.index.size() && without.index[j] == with.index[i])
      de.push_back(ciede2000(with.lab[i], without.lab[j]));
  }
  ASSERT_GT(de.size(), 0.9 * double(with.lab.size()));
  std::sort(de.begin(), de.end());
  EXPECT_LE(de[de.size() / 2], 2.0);
  EXPECT_LE(de[de.size() * 95 / 100], 2.0);
}

TEST(HdrOutput, IsTheRadianceOfThePatchesInCandelaPerSquareMetre) {
  test::gl_context();
  ScreenshotRequest r = back_wall_view(test::window_room_model().string());
  r.render.shading = Shading::Flat;  // a pixel is then exactly its patch's radiance
  r.eval.no_sun = true;  // the sun is drawn per pixel (tests/viewer/screenshot_test.cpp)
  const std::filesystem::path dir = std::filesystem::path(CA_BINARY_DIR) / "test-output";
  std::filesystem::create_directories(dir);
  r.hdr = (dir / "perceived-view.hdr").string();
  r.png = (dir / "perceived-view.png").string();
  std::filesystem::remove(r.hdr);
  render_screenshot(r, nullptr);
  const HdrImage hdr = read_rgbe(r.hdr);
  ASSERT_EQ(hdr.width, kWidth);
  ASSERT_EQ(hdr.height, kHeight);

  HeadlessView headless(r.file);
  headless.evaluate(r.eval);
  const Model& m = headless.tables();
  const Evaluation eval = headless.evaluator().read_back();
  const Camera camera = make_camera(m, r.view, double(kWidth) / kHeight);
  RenderInfo info;
  headless.renderer().render(camera, kWidth, kHeight, r.render, &info);
  int checked = 0;
  for (std::size_t i = 0; i < info.patch_ids.size(); i += 3) {
    const std::uint32_t p = info.patch_ids[i];
    if (p == RenderInfo::kNoPatch || m.materials[m.patch_material[p]].kind == MaterialKind::Glazing)
      continue;
    const Rgb want = eval.patch_radiosity[p] / kPi;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(hdr.rgb[3 * i + c], want[c], want.max_component() / 100 + 1e-6)
          << "pixel " << i << " patch " << p;
    ++checked;
  }
  EXPECT_GT(checked, 1000);
}

}  // namespace
}  // namespace ca
