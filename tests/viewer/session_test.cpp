#include "viewer/session.h"

#include <gtest/gtest.h>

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
  int compared = 0;
  for (int y = 5; y < 100; y += 10)
    for (int x = 5; x < 160; x += 10) {
      const Readout a = gpu.pick(x, y), b = cpu.pick(x, y);
      ASSERT_EQ(a.patch, b.patch);
      if (a.patch == RenderInfo::kNoPatch) continue;
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.radiosity[c], b.radiosity[c], 1e-5 * (1 + b.radiosity[c]));
      EXPECT_NEAR(a.illuminance_lx, b.illuminance_lx, 1e-5 * (1 + b.illuminance_lx));
      ++compared;
    }
  EXPECT_GT(compared, 100);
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
