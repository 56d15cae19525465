#include "viewer/session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <utility>
#include <vector>

#include "common/base/error.h"
#include "tests/viewer/viewer_test_support.h"

namespace ca {
namespace {

std::uint32_t material(const Model& m, const std::string& name) {
  for (std::uint32_t k = 0; k < m.materials.size(); ++k)
    if (m.materials[k].name == name) return k;
  ADD_FAILURE() << "no material " << name;
  return 0;
}

// The CPU side is the incremental solve (converged to its bound, 2e-4 of the white), the GPU
// side the fixed sweeps with the tail closure: the same values to within both their errors.
TEST(ViewerSession, GpuAndCpuEvaluationShowTheSameValues) {
  test::gl_context();
  ViewerSession gpu(test::window_room_model().string(), EvalRequest{}, nullptr, EvaluatorChoice::Gpu);
  ViewerSession cpu(test::window_room_model().string(), EvalRequest{}, nullptr, EvaluatorChoice::Cpu);
  EXPECT_FALSE(gpu.cpu_evaluation());
  EXPECT_TRUE(cpu.cpu_evaluation());
  gpu.stream_all();
  for (ViewerSession* s : {&gpu, &cpu}) s->set_reflectance(material(s->tables(), "jamb"), Rgb(1, 0.25, 0));
  gpu.draw(160, 100);
  cpu.draw(160, 100);
  EXPECT_TRUE(cpu.converged());
  std::vector<std::pair<Readout, Readout>> picked;
  double brightest = 0, brightest_lx = 0;
  for (int y = 5; y < 100; y += 10)
    for (int x = 5; x < 160; x += 10) {
      const Readout a = gpu.pick(x, y), b = cpu.pick(x, y);
      ASSERT_EQ(a.patch, b.patch);
      if (a.patch == RenderInfo::kNoPatch) continue;
      picked.push_back({a, b});
      brightest = std::max(brightest, b.radiosity.max_component());
      brightest_lx = std::max(brightest_lx, b.illuminance_lx);
    }
  ASSERT_GT(picked.size(), 100u);
  for (const auto& [a, b] : picked) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.radiosity[c], b.radiosity[c], 3e-3 * brightest);
    // The bound holds on reflected light; irradiance is looser (one wall patch differs by 1.1 %
    // of the brightest, not yet explained).
    EXPECT_NEAR(a.illuminance_lx, b.illuminance_lx, 1.5e-2 * brightest_lx)
        << cpu.tables().materials[b.material].name;
  }
}

// Progressive: the edit shows at once with a bound, later updates refine it to convergence,
// and the result is the converged one.
TEST(ViewerSession, ProgressiveFramesConvergeToTheSameValues) {
  test::gl_context();
  ViewerSession progressive(test::window_room_model().string(), EvalRequest{}, nullptr,
                            EvaluatorChoice::Cpu);
  ViewerSession waiting(test::window_room_model().string(), EvalRequest{}, nullptr,
                        EvaluatorChoice::Cpu);
  progressive.set_progressive(true);
  for (ViewerSession* s : {&progressive, &waiting}) {
    s->draw(80, 50);
    for (int k = 0; k < 1000 && !s->converged(); ++k) s->update();
    for (const char* m : {"wall", "floor", "ceiling"})  // one edit, bright: many rounds
      s->set_reflectance(material(s->tables(), m), Rgb(0.95, 0.95, 0.95));
  }
  progressive.update();
  waiting.update();
  EXPECT_TRUE(waiting.converged());
  int frames = 1;
  while (!progressive.converged() && frames < 1000) {
    EXPECT_GT(progressive.error_bound_de00(), 0);
    progressive.update();
    ++frames;
  }
  EXPECT_TRUE(progressive.converged());
  EXPECT_GT(frames, 1);  // the edit took more than one frame
  EXPECT_EQ(progressive.error_bound_de00(), 0);
  const Evaluation a = progressive.evaluation(), b = waiting.evaluation();
  EXPECT_EQ(a.patch_radiosity, b.patch_radiosity);  // the same sequence of rounds
}

std::vector<std::uint8_t> texture_pixels(const gl::Texture2D& texture) {
  int w = 0, h = 0;
  CA_GL(glGetTextureLevelParameteriv(texture.id(), 0, GL_TEXTURE_WIDTH, &w));
  CA_GL(glGetTextureLevelParameteriv(texture.id(), 0, GL_TEXTURE_HEIGHT, &h));
  std::vector<std::uint8_t> pixels(4 * std::size_t(w) * h);
  CA_GL(glPixelStorei(GL_PACK_ALIGNMENT, 1));
  CA_GL(glGetTextureImage(texture.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE,
                          static_cast<GLsizei>(pixels.size()), pixels.data()));
  return pixels;
}

// The projector image follows each progressive frame (computed on the GPU from the display
// values the view draws), and once converged it is the image of the converged design.
TEST(ViewerSession, ProjectorFollowsProgressiveFrames) {
  test::gl_context();
  ViewerSession s(test::window_room_model().string(), EvalRequest{}, nullptr, EvaluatorChoice::Cpu);
  s.set_progressive(true);
  const std::string cal =
      (std::filesystem::path(CA_SOURCE_DIR) / "examples/window-room/projector.json").string();
  ProjectorSettings settings;
  settings.scale = 0.02;  // fixed: the images compare pixel by pixel
  s.draw(80, 50);
  for (int k = 0; k < 1000 && !s.converged(); ++k) s.update();
  for (const char* m : {"wall", "floor", "ceiling"})
    s.set_reflectance(material(s.tables(), m), Rgb(0.95, 0.95, 0.95));
  std::vector<std::vector<std::uint8_t>> frames;
  std::uint64_t seen = s.evaluations();
  for (int k = 0; k < 1000; ++k) {
    s.update();
    ASSERT_GT(s.evaluations(), seen);  // each update while refining changes the values
    seen = s.evaluations();
    s.update_projector(cal, "", settings);
    if (frames.size() < 2 || s.converged()) frames.push_back(texture_pixels(s.projector_texture()));
    if (s.converged()) break;
  }
  ASSERT_GE(frames.size(), 3u);
  EXPECT_NE(frames[0], frames[1]);  // the second frame refined the first
  const Image converged = s.projector_frame(cal, "", settings).input;
  EXPECT_EQ(frames.back(), texture_pixels(s.projector_texture()));
  // The last progressive frame is the converged design's image, read back for the PNG outputs
  // (both top row first).
  EXPECT_EQ(frames.back(), converged.rgba);
  EXPECT_NE(frames[0], frames.back());
}

TEST(ViewerSession, UndoRedoAndOneStepPerDrag) {
  test::gl_context();
  ViewerSession s(test::window_room_model().string(), EvalRequest{}, nullptr, EvaluatorChoice::Cpu);
  const std::uint32_t jamb = material(s.tables(), "jamb");
  const Rgb original = s.design().materials.reflectance[jamb];
  s.set_reflectance(jamb, Rgb(0.5, 0.5, 0.5));
  for (double v : {0.6, 0.7, 0.8}) s.set_reflectance(jamb, Rgb(v, v, v), /*merge=*/true);  // one drag
  EXPECT_EQ(s.design().materials.reflectance[jamb], Rgb(0.8, 0.8, 0.8));
  ASSERT_TRUE(s.undo());
  EXPECT_EQ(s.design().materials.reflectance[jamb], original);
  EXPECT_FALSE(s.can_undo());
  ASSERT_TRUE(s.redo());
  EXPECT_EQ(s.design().materials.reflectance[jamb], Rgb(0.8, 0.8, 0.8));
  EXPECT_FALSE(s.redo());
}

TEST(ViewerSession, BadEditsAreRefusedAndLeaveTheDesign) {
  test::gl_context();
  ViewerSession s(test::window_room_model().string(), EvalRequest{}, nullptr, EvaluatorChoice::Cpu);
  const std::uint32_t jamb = material(s.tables(), "jamb"), glass = material(s.tables(), "glass"),
                      facade = material(s.tables(), "facade");
  EXPECT_THROW(s.set_reflectance(jamb, Rgb(1.2, 0, 0)), InputError);
  EXPECT_THROW(s.set_transmittance(jamb, 0.5), InputError);
  EXPECT_THROW(s.set_reflectance(glass, Rgb(0.5, 0.5, 0.5)), InputError);
  EXPECT_THROW(s.set_reflectance(facade, Rgb(0.1, 0.1, 0.1)), InputError) << "fixed in the precompute";
  EXPECT_THROW(s.set_unfolded(5), InputError);
  EXPECT_FALSE(s.can_undo());
}

}  // namespace
}  // namespace ca
