#include "viewer/gpu_evaluator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common/evaluation/eval_request.h"
#include "common/file/model_file.h"
#include "tests/viewer/viewer_test_support.h"

namespace ca {
namespace {

// Largest relative difference over every patch, channel and quantity (irradiance,
// radiosity, sensor illuminance); values below `floor` of the largest count as `floor`.
double max_relative_error(const Evaluation& gpu, const Evaluation& cpu) {
  double largest = 0;
  for (const Rgb& h : cpu.patch_irradiance) largest = std::max(largest, h.max_component());
  const double floor = 1e-9 * largest;
  double worst = 0;
  auto compare = [&](const std::vector<Rgb>& a, const std::vector<Rgb>& b) {
    EXPECT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(a[i][c] - b[i][c]) / std::max(std::abs(b[i][c]), floor));
  };
  compare(gpu.patch_irradiance, cpu.patch_irradiance);
  compare(gpu.patch_radiosity, cpu.patch_radiosity);
  compare(gpu.sensor_irradiance, cpu.sensor_irradiance);
  return worst;
}

struct Fixture {
  ModelFile file{test::window_room_model()};
  Model model = read_model(test::window_room_model());
  SkyDome dome{model.equations.sky_leaf_level};

  LightState light(const MaterialState& materials, const Vec3& sun) const {
    Daylight d;
    d.sky_type = 12;
    d.sun_direction = glm::normalize(sun);
    return make_light_state(model, dome, d, materials);
  }
};

// A south-west sun (world: x east, y north, z up) that reaches into the room.
const Vec3 kSun{-0.4, -0.6, 0.55};

TEST(GpuEvaluator, MatchesCpuEvaluatorOnEveryPatch) {
  test::gl_context();
  Fixture f;
  GpuModel gpu_model(f.file, 100000);
  gpu_model.stream_all();
  GpuEvaluator gpu(gpu_model);
  const MaterialState materials = MaterialState::defaults(f.model);
  const LightState light = f.light(materials, kSun);
  gpu.set_materials(materials);
  gpu.set_light(light);
  gpu.update();
  EXPECT_FALSE(gpu.partial());
  EXPECT_LT(max_relative_error(gpu.read_back(), evaluate(f.model, materials, light)), 1e-5);
}

TEST(GpuEvaluator, FullPassMatchesCpuWithoutTail) {
  test::gl_context();
  Fixture f;
  GpuModel gpu_model(f.file);
  gpu_model.stream_all();
  GpuEvaluator gpu(gpu_model);
  const MaterialState materials = MaterialState::defaults(f.model);
  const LightState light = f.light(materials, kSun);
  EvaluationOptions options;
  options.tail_closure = false;
  gpu.set_materials(materials);
  gpu.set_light(light);
  gpu.set_options(options);
  gpu.update(UpdateMode::Full);
  EXPECT_LT(max_relative_error(gpu.read_back(), evaluate(f.model, materials, light, options)), 1e-5);
}

// After a material edit only the runs are recombined; after a sun move only the light sums
// are redone: both must give what a fresh CPU evaluation of the new state gives.
TEST(GpuEvaluator, SeparableEditsMatchCpu) {
  test::gl_context();
  Fixture f;
  GpuModel gpu_model(f.file);
  gpu_model.stream_all();
  GpuEvaluator gpu(gpu_model);
  MaterialState materials = MaterialState::defaults(f.model);
  gpu.set_materials(materials);
  gpu.set_light(f.light(materials, kSun));
  gpu.update();

  EvalRequest edit;
  edit.materials = {"jamb=0.1,0.5,0.2", "wall=#a0b0ff"};
  edit.transmittances = {"glass=0.5"};
  materials = edit.material_state(f.model);
  gpu.set_materials(materials);
  gpu.update();
  EXPECT_LT(max_relative_error(gpu.read_back(), evaluate(f.model, materials, f.light(materials, kSun))), 1e-5);

  const Vec3 sun2{0.3, -0.8, 0.4};
  gpu.set_light(f.light(materials, sun2));
  gpu.update();
  EXPECT_LT(max_relative_error(gpu.read_back(), evaluate(f.model, materials, f.light(materials, sun2))), 1e-5);
}

// Before the terms are in, the first picture is the direct sky and sun alone.
TEST(GpuEvaluator, FirstPictureIsDirectSkyAndSun) {
  test::gl_context();
  Fixture f;
  GpuModel gpu_model(f.file, 50000);
  while (!gpu_model.direct_ready()) ASSERT_TRUE(gpu_model.stream_next());
  ASSERT_FALSE(gpu_model.complete());
  GpuEvaluator gpu(gpu_model);
  const MaterialState materials = MaterialState::defaults(f.model);
  const LightState light = f.light(materials, kSun);
  gpu.set_materials(materials);
  gpu.set_light(light);
  gpu.update();
  EXPECT_TRUE(gpu.partial());
  const Evaluation e = gpu.read_back();
  const std::vector<Rgb> mono = monomial_values(f.model, materials);
  double worst = 0, largest = 0;
  for (std::size_t i = 0; i < f.model.patch_count(); ++i) {
    const Rgb want = direct_sky_and_sun(f.model.equations.patches, i, f.model.patch_normal[i], light, mono);
    largest = std::max(largest, want.max_component());
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(e.patch_irradiance[i][c] - want[c]));
  }
  EXPECT_GT(largest, 1000.0);  // the sun is in the room
  EXPECT_LT(worst, 1e-6 * largest);
}

TEST(GpuEvaluator, StreamingReportsProgressToTheEnd) {
  test::gl_context();
  Fixture f;
  GpuModel gpu_model(f.file, 100000);
  std::uint64_t calls = 0, last = 0;
  gpu_model.stream_all([&](const StreamProgress& p) {
    ++calls;
    EXPECT_GE(p.rows_done, last);
    last = p.rows_done;
    EXPECT_EQ(p.rows_total, gpu_model.rows_total());
  });
  EXPECT_TRUE(gpu_model.complete());
  EXPECT_EQ(last, gpu_model.rows_total());
  EXPECT_GT(calls, 6u);  // more than one chunk for the terms
}

}  // namespace
}  // namespace ca
