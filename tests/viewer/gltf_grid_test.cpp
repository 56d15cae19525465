// glTF out (viewer/gltf_export.h): the file's structure, its colours against the viewer's
// picture, and its re-import as geometry; the grids in the view and on the colour card
// (viewer/grid_overlay.h).
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/colour/colour.h"
#include "common/evaluation/grid_stats.h"
#include "common/file/model_file.h"
#include "common/scene/scene.h"
#include "tests/viewer/viewer_test_support.h"
#include "viewer/colour_card.h"
#include "viewer/gltf_export.h"
#include "viewer/grid_overlay.h"
#include "viewer/headless.h"

namespace ca {
namespace {

namespace fs = std::filesystem;

fs::path out_dir(const std::string& name) {
  const fs::path d = fs::path(CA_BINARY_DIR) / "test-output" / name;
  fs::create_directories(d);
  return d;
}

tinygltf::Model load_glb(const fs::path& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model g;
  std::string err, warn;
  const bool ok = path.extension() == ".glb"
                      ? loader.LoadBinaryFromFile(&g, &err, &warn, path.string())
                      : loader.LoadASCIIFromFile(&g, &err, &warn, path.string());
  EXPECT_TRUE(ok) << err;
  return g;
}

// The floats of a VEC3 FLOAT accessor, checked to lie within its view and buffer.
std::vector<float> floats_of(const tinygltf::Model& g, int accessor) {
  const tinygltf::Accessor& a = g.accessors.at(std::size_t(accessor));
  EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  EXPECT_EQ(a.type, TINYGLTF_TYPE_VEC3);
  const tinygltf::BufferView& v = g.bufferViews.at(std::size_t(a.bufferView));
  const tinygltf::Buffer& b = g.buffers.at(std::size_t(v.buffer));
  EXPECT_LE(v.byteOffset + v.byteLength, b.data.size());
  EXPECT_LE(a.byteOffset + a.count * 12, v.byteLength);
  std::vector<float> out(a.count * 3);
  std::memcpy(out.data(), b.data.data() + v.byteOffset + a.byteOffset, out.size() * 4);
  return out;
}

ScreenshotRequest overcast_flat_view() {
  ScreenshotRequest shot;
  shot.file = test::window_room_model().string();
  shot.width = 160;
  shot.height = 100;
  shot.render.shading = Shading::Flat;
  shot.eval.sky = 1;
  shot.eval.no_sun = true;
  return shot;
}

TEST(GltfExport, NodePerMaterialAccessorsWithinBuffersAndColoursOfTheView) {
  test::gl_context();
  const ScreenshotRequest shot = overcast_flat_view();
  const fs::path glb = out_dir("gltf") / "room.glb";
  fs::remove(glb);
  const GltfExportSummary summary = export_gltf(shot, glb.string(), nullptr);

  // The viewer's picture of the same view, and its values.
  HeadlessView headless(shot.file);
  headless.evaluate(shot.eval);
  const Model& model = headless.tables();
  const Evaluation eval = headless.evaluator().read_back();
  RenderInfo info;
  const Image image =
      headless.renderer().render(make_camera(model, shot.view, double(shot.width) / shot.height),
                                 shot.width, shot.height, shot.render, &info);

  const tinygltf::Model g = load_glb(glb);
  EXPECT_EQ(g.asset.version, "2.0");
  ASSERT_EQ(g.scenes.size(), 1u);
  ASSERT_EQ(g.buffers.size(), 1u);
  EXPECT_EQ(g.buffers[0].data.size(), summary.bytes);
  EXPECT_EQ(summary.triangles, model.patch_count());
  std::size_t materials_used = 0, triangles = 0;
  // Per patch: its node and its first vertex there.
  std::vector<std::pair<std::size_t, std::size_t>> where(model.patch_count());
  for (std::uint32_t m = 0; m < model.materials.size(); ++m) {
    std::size_t k = 0;
    for (std::size_t p = 0; p < model.patch_count(); ++p)
      if (model.patch_material[p] == m) where[p] = {materials_used, 3 * k++};
    if (k > 0) ++materials_used;
  }
  ASSERT_EQ(g.nodes.size(), materials_used);
  std::vector<std::vector<float>> colours, radiance;
  for (std::size_t n = 0; n < g.nodes.size(); ++n) {
    const tinygltf::Node& node = g.nodes[n];
    const tinygltf::Mesh& mesh = g.meshes.at(std::size_t(node.mesh));
    ASSERT_EQ(mesh.primitives.size(), 1u);
    const tinygltf::Primitive& prim = mesh.primitives[0];
    EXPECT_EQ(prim.mode, TINYGLTF_MODE_TRIANGLES);
    const tinygltf::Material& mat = g.materials.at(std::size_t(prim.material));
    EXPECT_EQ(mat.name, node.name);
    const std::optional<MaterialId> id = [&]() -> std::optional<MaterialId> {
      for (std::uint32_t m = 0; m < model.materials.size(); ++m)
        if (model.materials[m].name == node.name) return MaterialId(m);
      return std::nullopt;
    }();
    ASSERT_TRUE(id) << node.name;
    const Rgb rho = headless.materials().reflectance[id->value];
    EXPECT_NEAR(mat.pbrMetallicRoughness.baseColorFactor[0], rho.r, 1e-12);
    EXPECT_NEAR(mat.pbrMetallicRoughness.baseColorFactor[1], rho.g, 1e-12);
    EXPECT_NEAR(mat.pbrMetallicRoughness.baseColorFactor[2], rho.b, 1e-12);
    const std::uint32_t patches = model.materials[id->value].patch_count;
    const tinygltf::Accessor& pos = g.accessors.at(std::size_t(prim.attributes.at("POSITION")));
    EXPECT_EQ(pos.count, 3u * patches) << node.name;
    const std::vector<float> p = floats_of(g, prim.attributes.at("POSITION"));
    ASSERT_EQ(pos.minValues.size(), 3u);
    for (int c = 0; c < 3; ++c) {
      float lo = 1e30f, hi = -1e30f;
      for (std::size_t i = std::size_t(c); i < p.size(); i += 3) {
        lo = std::min(lo, p[i]);
        hi = std::max(hi, p[i]);
      }
      EXPECT_EQ(pos.minValues[std::size_t(c)], double(lo));
      EXPECT_EQ(pos.maxValues[std::size_t(c)], double(hi));
    }
    for (const char* attribute : {"NORMAL", "COLOR_0", "_RADIANCE"})
      EXPECT_EQ(g.accessors.at(std::size_t(prim.attributes.at(attribute))).count, pos.count);
    colours.push_back(floats_of(g, prim.attributes.at("COLOR_0")));
    radiance.push_back(floats_of(g, prim.attributes.at("_RADIANCE")));
    triangles += pos.count / 3;
  }
  EXPECT_EQ(triangles, model.patch_count());

  // Every pixel inside a patch (its 3 x 3 neighbourhood the same opaque patch) shows the
  // exported colour of that patch to 1/255; the radiance attribute is B / pi.
  int compared = 0, worst = 0;
  for (int y = 1; y + 1 < shot.height; ++y)
    for (int x = 1; x + 1 < shot.width; ++x) {
      const std::uint32_t id = info.patch_ids[std::size_t(y) * shot.width + x];
      if (id == RenderInfo::kNoPatch ||
          model.materials[model.patch_material[id]].kind != MaterialKind::Diffuse)
        continue;
      bool inside = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          inside = inside && info.patch_ids[std::size_t(y + dy) * shot.width + x + dx] == id;
      if (!inside) continue;
      const auto [node, vertex] = where[id];
      const Rgb linear(colours[node][3 * vertex], colours[node][3 * vertex + 1],
                       colours[node][3 * vertex + 2]);
      const Srgb8 exported = srgb8_from_linear(linear);
      const std::uint8_t* shown = image.pixel(x, y);
      worst = std::max({worst, std::abs(int(shown[0]) - int(exported.r)),
                        std::abs(int(shown[1]) - int(exported.g)),
                        std::abs(int(shown[2]) - int(exported.b))});
      ++compared;
      const Rgb l = eval.patch_radiosity[id] / kPi;
      EXPECT_NEAR(radiance[node][3 * vertex + 1], l.g, 1e-5 * l.g + 1e-9);
    }
  EXPECT_GT(compared, 500);
  EXPECT_LE(worst, 1);
}

TEST(GltfExport, GlbAndGltfReimportWithTheSameTriangleCount) {
  test::gl_context();
  ScreenshotRequest shot = overcast_flat_view();
  const fs::path dir = out_dir("gltf-reimport");
  const GltfExportSummary glb = export_gltf(shot, (dir / "room.glb").string(), nullptr);
  const GltfExportSummary text = export_gltf(shot, (dir / "room.gltf").string(), nullptr);
  EXPECT_TRUE(fs::exists(dir / "room.bin"));
  EXPECT_EQ(fs::file_size(dir / "room.bin"), text.bytes);
  for (const char* name : {"room.glb", "room.gltf"}) {
    std::ofstream(dir / "scene.json") << "{\"geometry\": \"" << name << "\"}\n";
    const Scene scene = load_scene(dir / "scene.json");
    EXPECT_EQ(scene.mesh.triangles.size(), glb.triangles) << name;
    EXPECT_EQ(scene.dropped.total(), 0) << name;
  }
}

TEST(GltfExport, BadPathsFailBeforeAnyWork) {
  EXPECT_THROW(check_gltf_path("out.obj", "--export-gltf"), InputError);
  EXPECT_THROW(check_gltf_path("/no/such/folder/out.glb", "--export-gltf"), InputError);
  EXPECT_NO_THROW(check_gltf_path("out.GLB", "--export-gltf"));
}

TEST(GridOverlay, RampMatchesTheScale) {
  EXPECT_DOUBLE_EQ(false_colour_position(10, 10, 1000), 0);
  EXPECT_DOUBLE_EQ(false_colour_position(100, 10, 1000), 0.5);
  EXPECT_DOUBLE_EQ(false_colour_position(1e5, 10, 1000), 1);
  const Rgb mid = false_colour_ramp(0.5);  // green
  EXPECT_DOUBLE_EQ(mid.r, 0);
  EXPECT_DOUBLE_EQ(mid.g, 1);
  EXPECT_DOUBLE_EQ(mid.b, 0);
}

// The grid test model (tests/common/grid-window-room.json, a 10 x 8 grid at 0.85 m).
std::string grid_model() { return std::string(CA_BINARY_DIR) + "/grid-window-room.h5"; }

TEST(GridPlane, DISABLED_PointsShowTheirValuesLegendColour) {
  test::gl_context();
  const int w = 320, h = 200;
  HeadlessView headless(grid_model());
  EvalRequest eval;
  eval.sky = 1;
  eval.no_sun = true;
  headless.evaluate(eval);
  const Model& model = headless.tables();
  const Evaluation e = headless.evaluator().read_back();
  const GridOverlay overlay =
      make_grid_overlay(model, headless.daylight(), headless.light(), e,
                        gpu_sensor_evaluator(headless.evaluator(), headless.light()), 300);
  ASSERT_EQ(overlay.stats.size(), 1u);
  ASSERT_EQ(overlay.cells.size(), 80u);
  ViewRequest view;
  view.eye = Vec3(2.5, -2.0, 2.6);
  view.target = Vec3(2.5, -1.6, 0.0);
  view.fov_y_deg = 90;
  const Camera camera = make_camera(model, view, double(w) / h);
  Renderer& renderer = headless.renderer();
  renderer.set_grid_overlay(&overlay);
  RenderSettings settings;
  RenderInfo info;
  const Image image = renderer.render(camera, w, h, settings, &info);
  renderer.set_grid_overlay(nullptr);
  write_png(image, (out_dir("grid-plane") / "plane.png").string());
  EXPECT_EQ(info.grid_lo, overlay.lo);
  EXPECT_EQ(info.grid_hi, overlay.hi);
  // The legend bar as the renderer places it (viewer/renderer.cpp): rows bottom-up from
  // 5 % to 95 % of the height, at x0 .. x0 + bar_w.
  const double bar_w = std::max(12.0, 0.03 * w), y0 = 0.05 * h, y1 = h - 0.05 * h;
  const int legend_x = int(w - bar_w - 130 + bar_w / 2);
  const std::vector<ModelGrid> grids = model_grids(model);
  int checked = 0;
  for (std::size_t k = 0; k < grids[0].sensors.size(); ++k) {
    const ModelSensor& s = model.sensors[grids[0].sensors[k]];
    const std::optional<glm::dvec2> px = camera.project(s.position, w, h);
    if (!px || px->x < 4 || px->y < 4 || px->x > legend_x - 20 || px->y > h - 4) continue;
    const double lx = e.sensor_irradiance[grids[0].sensors[k]].luminance();
    const double t = false_colour_position(lx, overlay.lo, overlay.hi);
    const std::uint8_t* shown = image.pixel(int(px->x), int(px->y));
    const Srgb8 expected = srgb8_from_linear(srgb_decode(false_colour_ramp(t)));
    // The legend's rows around the value's place: the point's colour lies between them.
    const int row_up = int(std::floor(y0 + t * (y1 - y0)));
    int lo[3] = {255, 255, 255}, hi[3] = {0, 0, 0};
    for (int r = std::max(int(y0) + 1, row_up - 1); r <= std::min(int(y1) - 2, row_up + 1); ++r) {
      const std::uint8_t* l = image.pixel(legend_x, h - 1 - r);
      for (int c = 0; c < 3; ++c) {
        lo[c] = std::min(lo[c], int(l[c]));
        hi[c] = std::max(hi[c], int(l[c]));
      }
    }
    const int want[3] = {expected.r, expected.g, expected.b};
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(int(shown[c]), want[c], 1) << "point " << k << " channel " << c;
      EXPECT_GE(int(shown[c]), lo[c] - 2) << "point " << k << " channel " << c;
      EXPECT_LE(int(shown[c]), hi[c] + 2) << "point " << k << " channel " << c;
    }
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

TEST(GridPlane, DISABLED_WallsInFrontHideThePlane) {
  test::gl_context();
  const int w = 160, h = 100;
  HeadlessView headless(grid_model());
  EvalRequest eval;
  eval.sky = 1;
  eval.no_sun = true;
  headless.evaluate(eval);
  const Model& model = headless.tables();
  const GridOverlay overlay = make_grid_overlay(
      model, headless.daylight(), headless.light(), headless.evaluator().read_back(),
      gpu_sensor_evaluator(headless.evaluator(), headless.light()), 300);
  // From outside, 4 m in front of the window (its panes' mean centre along their normal, the
  // outside), looking at it: the plane shows through the glazing, never over the facade.
  Vec3 centre(0), normal(0);
  double area = 0;
  for (std::size_t p = 0; p < model.patch_count(); ++p)
    if (model.materials[model.patch_material[p]].kind == MaterialKind::Glazing) {
      centre += model.patch_area[p] * model.patch_centroid[p];
      normal += model.patch_area[p] * model.patch_normal[p];
      area += model.patch_area[p];
    }
  ASSERT_GT(area, 0);
  centre /= area;
  normal = glm::normalize(normal);
  ViewRequest view;
  view.eye = centre + 4.0 * normal + Vec3(0, 0, 0.6);
  view.target = centre - normal;
  const Camera camera = make_camera(model, view, double(w) / h);
  RenderSettings settings;
  settings.legend = false;
  Renderer& renderer = headless.renderer();
  RenderInfo info;
  const Image without = renderer.render(camera, w, h, settings, &info);
  renderer.set_grid_overlay(&overlay);
  const Image with = renderer.render(camera, w, h, settings, nullptr);
  renderer.set_grid_overlay(nullptr);
  int opaque_changed = 0, glazing_changed = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint32_t id = info.patch_ids[std::size_t(y) * w + x];
      if (id == RenderInfo::kNoPatch) continue;
      const bool changed = std::memcmp(with.pixel(x, y), without.pixel(x, y), 3) != 0;
      if (model.materials[model.patch_material[id]].kind == MaterialKind::Glazing)
        glazing_changed += changed ? 1 : 0;
      else
        opaque_changed += changed ? 1 : 0;
    }
  EXPECT_EQ(opaque_changed, 0);
  EXPECT_GT(glazing_changed, 20);
}

// "a,b,,c" -> fields.
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string f;
  while (std::getline(s, f, ',')) out.push_back(f);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

TEST(GridPlane, DISABLED_CardListsTheNumbersOfCaEvalGrids) {
  test::gl_context();
  const fs::path dir = out_dir("grid-card");
  const fs::path csv = dir / "grids.csv";
  fs::remove(csv);
  const std::string command = std::string(CA_BINARY_DIR) + "/common/ca-eval " + grid_model() +
                              " --sky 1 --no-sun --grid-target 200 --grids " + csv.string() +
                              " > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  std::ifstream in(csv);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  const std::vector<std::string> f = split_csv(row);
  ASSERT_EQ(f.size(), 13u) << row;

  ScreenshotRequest shot;
  shot.file = grid_model();
  shot.width = 160;
  shot.height = 100;
  shot.eval.sky = 1;
  shot.eval.no_sun = true;
  shot.grid_target_lx = 200;
  shot.grid_plane = true;
  ColourCardRequest card;
  card.pdf = (dir / "card.pdf").string();
  const ColourCardResult result = render_colour_card(shot, card, nullptr);
  ASSERT_EQ(result.data.grids.size(), 1u);
  const GridStats& g = result.data.grids[0];
  EXPECT_EQ(g.name, f[0]);
  EXPECT_EQ(g.columns, std::stoi(f[1]));
  EXPECT_EQ(g.rows, std::stoi(f[2]));
  const double close = 1e-6;
  EXPECT_NEAR(g.mean_lx / std::stod(f[4]), 1, close);
  EXPECT_NEAR(g.min_lx / std::stod(f[5]), 1, close);
  EXPECT_NEAR(g.max_lx / std::stod(f[6]), 1, close);
  EXPECT_NEAR(g.uniformity, std::stod(f[7]), 1e-6);
  EXPECT_EQ(g.target_lx, std::stod(f[8]));
  EXPECT_NEAR(100 * g.points_at_target, std::stod(f[9]), 1e-4);
  EXPECT_NEAR(100 * g.area_at_target, std::stod(f[10]), 1e-4);
  ASSERT_TRUE(g.df_mean_pct);
  EXPECT_NEAR(*g.df_mean_pct / std::stod(f[11]), 1, close);
  EXPECT_NEAR(*g.df_median_pct / std::stod(f[12]), 1, close);
  // The card's text carries them, written from the CSV's values.
  std::string text;
  for (const std::string& line : card_grid_lines(result.data)) text += line + "\n";
  char buf[200];
  std::snprintf(buf, sizeof buf, "E mean %.4g lx (min %.4g, max %.4g), U0 %.3f", std::stod(f[4]),
                std::stod(f[5]), std::stod(f[6]), std::stod(f[7]));
  EXPECT_NE(text.find(buf), std::string::npos) << text << "\n" << buf;
  std::snprintf(buf, sizeof buf, "%.1f %% of the plane (%.1f %% of the points) at >= 200 lx",
                std::stod(f[10]), std::stod(f[9]));
  EXPECT_NE(text.find(buf), std::string::npos) << text << "\n" << buf;
  std::snprintf(buf, sizeof buf, "DF mean %.4g %% median %.4g %%", std::stod(f[11]),
                std::stod(f[12]));
  EXPECT_NE(text.find(buf), std::string::npos) << text << "\n" << buf;
}

}  // namespace
}  // namespace ca
