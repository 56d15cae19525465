#include "viewer/screenshot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "common/base/error.h"
#include "common/file/model_file.h"
#include "tests/viewer/viewer_test_support.h"
#include "viewer/gpu_model.h"

namespace ca {
namespace {

const Vec3 kSun = glm::normalize(Vec3(-0.4, -0.6, 0.55));  // south-west, through the window
constexpr int kWidth = 320, kHeight = 240;

struct Drawn {
  Model tables;
  Evaluation eval;
  LightState light;
  Camera camera;
  Image image;
  RenderInfo info;
  std::vector<float> radiance;  // cd/m² rgb per pixel, before the display model
};

Drawn draw_room(ViewKind kind = ViewKind::Perspective) {
  test::gl_context();
  const ModelFile file(test::window_room_model());
  Drawn d;
  d.tables = file.tables();
  GpuModel gpu_model(file);
  gpu_model.stream_all();
  GpuEvaluator evaluator(gpu_model);
  const MaterialState materials = MaterialState::defaults(d.tables);
  Daylight daylight;
  daylight.sun_direction = kSun;
  evaluator.set_materials(materials);
  d.light =
      make_light_state(d.tables, SkyDome(d.tables.equations.sky_leaf_level), daylight, materials);
  evaluator.set_light(d.light);
  evaluator.update();
  d.eval = evaluator.read_back();
  Renderer renderer(d.tables, evaluator);
  ViewRequest view;
  view.kind = kind;
  view.eye = Vec3(2.5, -0.8, 2.4);  // inside, looking down towards the window
  view.target = Vec3(2.5, -3.4, 0.3);
  view.fov_y_deg = 75;
  d.camera = make_camera(d.tables, view, double(kWidth) / kHeight);
  RenderSettings settings;
  settings.shading = Shading::Flat;  // a pixel is then exactly its patch's colour
  d.image = renderer.render(d.camera, kWidth, kHeight, settings, &d.info);
  d.radiance = renderer.read_radiance();
  return d;
}

const Drawn& room() {
  static const Drawn d = draw_room();
  return d;
}

// The pixel at the patch's centroid, if the patch is what is seen there.
std::optional<glm::ivec2> visible_pixel(const Drawn& d, std::uint32_t patch) {
  const auto p = d.camera.project(d.tables.patch_centroid[patch], kWidth, kHeight);
  if (!p) return std::nullopt;
  const glm::ivec2 px(static_cast<int>(std::floor(p->x)), static_cast<int>(std::floor(p->y)));
  if (px.x < 0 || px.y < 0 || px.x >= kWidth || px.y >= kHeight) return std::nullopt;
  if (d.info.patch_ids[std::size_t(px.y) * kWidth + px.x] != patch) return std::nullopt;
  return px;
}

std::uint32_t material(const Model& m, const std::string& name) {
  for (std::uint32_t k = 0; k < m.materials.size(); ++k)
    if (m.materials[k].name == name) return k;
  ADD_FAILURE() << "no material " << name;
  return 0;
}

// Where the ray from p towards the sun crosses the glazing's plane lies inside the glazing's
// extent: the sun reaches p through the window (geometry only, no evaluation).
bool sun_through_window(const Model& m, const Vec3& p) {
  Vec3 lo(1e300), hi(-1e300);
  for (std::size_t i = 0; i < m.patch_count(); ++i)
    if (m.materials[m.patch_material[i]].kind == MaterialKind::Glazing)
      for (std::uint32_t v : m.patch_vertices[i]) {
        lo = glm::min(lo, m.vertices[v]);
        hi = glm::max(hi, m.vertices[v]);
      }
  const double t = (lo.y - p.y) / kSun.y;  // the window is a plane of constant y
  const Vec3 q = p + kSun * t;
  return t > 0 && q.x > lo.x && q.x < hi.x && q.z > lo.z && q.z < hi.z;
}

TEST(Screenshot, PixelsShowTheirPatchesInTheDisplayModel) {
  // The shader's perceived mapping is the CPU's DisplayMapping::display().
  const Drawn& d = room();
  ASSERT_EQ(d.info.display.mode, DisplayMode::Perceived);
  int checked = 0;
  for (std::uint32_t p = 0; p < d.tables.patch_count(); p += 7) {
    const auto px = visible_pixel(d, p);
    if (!px) continue;
    if (d.tables.materials[d.tables.patch_material[p]].kind == MaterialKind::Glazing)
      continue;  // below
    // Where the sun can reach, the renderer draws it per pixel (below); elsewhere the pixel is
    // the patch's radiosity.
    if (glm::dot(d.tables.patch_normal[p], kSun) > 0) continue;
    const Rgb want = d.info.display.display(d.eval.patch_radiosity[p] / kPi);
    const std::uint8_t* got = d.image.pixel(px->x, px->y);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(got[c], 255 * want[c], 2.0) << "patch " << p << " channel " << c;
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

TEST(Screenshot, GlazingInAnElevationShowsTheDaylightItLetsThrough) {
  // Where the outside is not drawn (an orthographic elevation from the south): τ times the
  // unobstructed daylight on the pane's front, as luminance τ·E/π. (Perspective views look
  // through the pane: tests/viewer/window_view_test.cpp.)
  static const Drawn d = draw_room(ViewKind::ElevationSouth);
  const SkyDome dome(d.tables.equations.sky_leaf_level);
  const MaterialState materials = MaterialState::defaults(d.tables);
  int checked = 0;
  for (std::uint32_t p = 0; p < d.tables.patch_count(); ++p) {
    const std::uint32_t m = d.tables.patch_material[p];
    if (d.tables.materials[m].kind != MaterialKind::Glazing) continue;
    const auto px = visible_pixel(d, p);
    if (!px) continue;
    const Rgb through = unobstructed_irradiance(dome, d.light, materials.ground_reflectance,
                                                d.tables.patch_normal[p]) *
                        materials.transmittance[m];
    ASSERT_GT(through.luminance(), 1000);
    const Rgb want = d.info.display.display(through / kPi);
    const std::uint8_t* got = d.image.pixel(px->x, px->y);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(got[c], 255 * want[c], 2.0) << "glazing patch " << p << " channel " << c;
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

double luminance_at(const Drawn& d, int x, int y) {
  const float* c = &d.radiance[3 * (std::size_t(y) * kWidth + x)];
  return Rgb(c[0], c[1], c[2]).luminance();
}

TEST(Screenshot, SunPatchOnTheFloorIsWhereTheSunDirectionSays) {
  const Drawn& d = room();
  const std::uint32_t floor = material(d.tables, "floor");
  double lit_sum = 0, shade_sum = 0;
  int lit = 0, shade = 0;
  for (std::uint32_t p = 0; p < d.tables.patch_count(); ++p) {
    if (d.tables.patch_material[p] != floor) continue;
    const auto px = visible_pixel(d, p);
    if (!px) continue;
    const double y = luminance_at(d, px->x, px->y);
    if (sun_through_window(d.tables, d.tables.patch_centroid[p])) {
      lit_sum += y;
      ++lit;
    } else {
      shade_sum += y;
      ++shade;
    }
  }
  ASSERT_GT(lit, 5);
  ASSERT_GT(shade, 5);
  EXPECT_GT(lit_sum / lit, 2.0 * (shade_sum / shade));
}

TEST(Screenshot, SunPatchEdgesAreSharpAndCarryTheSunsLight) {
  // Points of the floor on a 2 cm grid whose neighbours 3 cm away in x and y are on the same
  // side of the sun patch's geometric edge (through the pane and past the reveals): drawn lit or
  // shaded as the geometry says, much closer to the edge than a 0.25 m patch (the patch-level sun
  // smears over whole patches). The lit side carries ρ·E_sun·cos·τ/π more than the shaded side.
  const Drawn& d = room();
  const Model& m = d.tables;
  const std::uint32_t floor = material(m, "floor");
  const test::WindowOpening opening(m);  // the window and its reveals: their shadows count
  double z = 0;
  for (std::uint32_t p = 0; p < m.patch_count(); ++p)
    if (m.patch_material[p] == floor) z = m.patch_centroid[p].z;
  std::vector<double> lit, shade;
  int near_edge = 0;
  for (double x = 0.02; x < 5; x += 0.02)
    for (double y = -4; y < 0; y += 0.02) {
      const Vec3 q(x, y, z + 1e-3);
      const bool l = opening.sun_through(q, kSun);
      bool clear = true;
      for (const Vec3& o :
           {Vec3(0.03, 0, 0), Vec3(-0.03, 0, 0), Vec3(0, 0.03, 0), Vec3(0, -0.03, 0)})
        clear &= opening.sun_through(q + o, kSun) == l;
      if (!clear) continue;
      const auto px = d.camera.project(q, kWidth, kHeight);
      if (!px || px->x < 0 || px->y < 0 || px->x >= kWidth || px->y >= kHeight) continue;
      const int ix = static_cast<int>(px->x), iy = static_cast<int>(px->y);
      const std::uint32_t id = d.info.patch_ids[std::size_t(iy) * kWidth + ix];
      if (id == RenderInfo::kNoPatch || m.patch_material[id] != floor) continue;
      bool edge_near = false;
      for (const Vec3& o : {Vec3(0.1, 0, 0), Vec3(-0.1, 0, 0), Vec3(0, 0.1, 0), Vec3(0, -0.1, 0)})
        edge_near |= opening.sun_through(q + o, kSun) != l;
      near_edge += edge_near;
      (l ? lit : shade).push_back(luminance_at(d, ix, iy));
    }
  ASSERT_GT(lit.size(), 50u);
  ASSERT_GT(shade.size(), 50u);
  ASSERT_GT(near_edge, 20);  // points within 3-10 cm of the edge are among them
  std::sort(lit.begin(), lit.end());
  std::sort(shade.begin(), shade.end());
  // Every lit point above every shaded one but the 1 % around pixel rounding.
  EXPECT_GT(lit[lit.size() / 100], shade[shade.size() * 99 / 100]);
  const MaterialState materials = MaterialState::defaults(m);
  const double rho = materials.reflectance[floor].luminance();
  double tau = 1;
  for (std::uint32_t k = 0; k < m.materials.size(); ++k)
    if (m.materials[k].kind == MaterialKind::Glazing) tau = materials.transmittance[k];
  const double sun =
      d.light.sun_normal_lx * d.light.sun_tint.luminance() * kSun.z * tau * rho / kPi;
  EXPECT_NEAR(lit[lit.size() / 2] - shade[shade.size() / 2], sun, 0.25 * sun);
}

TEST(Screenshot, JambIsTintedRed) {
  const Drawn& d = room();
  const std::uint32_t jamb = material(d.tables, "jamb");
  int seen = 0;
  for (std::uint32_t p = 0; p < d.tables.patch_count(); ++p) {
    if (d.tables.patch_material[p] != jamb) continue;
    const auto px = visible_pixel(d, p);
    if (!px) continue;
    const std::uint8_t* c = d.image.pixel(px->x, px->y);
    EXPECT_GT(c[0], 2 * c[1]) << "jamb patch " << p;
    ++seen;
  }
  EXPECT_GT(seen, 3);
}

TEST(Screenshot, WritesAPng) {
  ScreenshotRequest r;
  r.file = test::window_room_model().string();
  r.png = (std::filesystem::path(CA_BINARY_DIR) / "viewer-test-elevation.png").string();
  r.width = 64;
  r.height = 48;
  r.view.kind = ViewKind::ElevationSouth;
  r.render.quantity = DisplayQuantity::FalseLuminance;
  std::filesystem::remove(r.png);
  render_screenshot(r, nullptr);
  std::ifstream png(r.png, std::ios::binary);
  char magic[4] = {};
  png.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
}

TEST(Screenshot, MissingFileIsAClearError) {
  ScreenshotRequest r;
  r.file = "/nonexistent/room.h5";
  r.png = "/tmp/unused.png";
  try {
    render_screenshot(r, nullptr);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/room.h5: no such file"), std::string::npos)
        << e.what();
  }
}

TEST(Screenshot, NonHdf5FileIsAClearError) {
  const std::filesystem::path p = std::filesystem::path(CA_BINARY_DIR) / "viewer-test-not-hdf5.h5";
  std::ofstream(p) << "this is not an HDF5 file\n";
  ScreenshotRequest r;
  r.file = p.string();
  r.png = "/tmp/unused.png";
  try {
    render_screenshot(r, nullptr);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
}

TEST(Camera, DefaultPerspectiveLooksAtTheWindowFromInside) {
  const ModelFile file(test::window_room_model());
  const Camera c = make_camera(file.tables(), ViewRequest{}, 1.5);
  // The window is in the south wall (world y < 0 side), the room north of it.
  EXPECT_GT(c.eye.y, c.target.y + 1.0);
  EXPECT_NEAR(c.eye.z, c.target.z, 1e-9);
}

}  // namespace
}  // namespace ca
