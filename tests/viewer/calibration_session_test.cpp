// Click-to-calibrate without a window (viewer/calibration_session.h): a synthetic projector of
// known calibration; model corners of the window room are picked (a click near a corner
// snaps to it), the cross-hair is moved onto where the projector really shows them with
// whole-pixel key steps, confirmed, solved and saved; the files are read back.
#include "viewer/calibration_session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>

#include "common/file/model_file.h"
#include "tests/input_error_message.h"
#include "tests/viewer/viewer_test_support.h"

namespace ca {
namespace {

using test::message_of;

constexpr int kW = 640, kH = 400;

ProjectorCalibration truth() {
  std::ostringstream s;
  s << "{\"resolution\": [" << kW << ", " << kH << "], "
    << "\"intrinsics\": {\"fx\": 520, \"fy\": 520, \"cx\": 319.5, \"cy\": 300}, "
    << "\"pose\": {\"position\": [2.2, -0.5, 2.4], \"target\": [2.6, -4.0, 1.1]}, "
    << "\"output\": {\"flux_lm\": 3000}}";
  return parse_projector_calibration(JsonDocument("truth.json", s.str()));
}

const Model& model() {
  static const Model m = read_model(test::window_room_model());
  return m;
}

// Distinct model vertices the projector shows, one per cell of a 5 × 4 grid of the image
// (spread out), each with a patch it is a corner of.
std::vector<std::pair<Vec3, std::uint32_t>> corners_in_view(const ProjectorCalibration& c) {
  const Model& m = model();
  std::map<int, std::pair<Vec3, std::uint32_t>> cells;
  for (std::uint32_t p = 0; p < m.patch_count(); ++p)
    for (std::uint32_t v : m.patch_vertices[p]) {
      const Vec3& x = m.vertices[v];
      const auto px = c.project(x);
      if (!px || px->x < 10 || px->y < 10 || px->x > kW - 11 || px->y > kH - 11) continue;
      if (c.to_projector(x).z < 0.5) continue;
      const int cell = int(px->y * 4 / kH) * 5 + int(px->x * 5 / kW);
      // Per cell the vertex nearest to the cell's centre.
      const glm::dvec2 centre((cell % 5 + 0.5) * kW / 5, (cell / 5 + 0.5) * kH / 4);
      auto it = cells.find(cell);
      if (it == cells.end() ||
          glm::length(*px - centre) < glm::length(*c.project(it->second.first) - centre))
        cells[cell] = {x, p};
    }
  std::vector<std::pair<Vec3, std::uint32_t>> out;
  for (const auto& [cell, v] : cells) out.push_back(v);
  return out;
}

// Moves the cross-hair onto `target` with key steps (10 px, then 1 px) as a person would.
void steer(CalibrationSession& s, const glm::dvec2& target) {
  for (int guard = 0; guard < 1000; ++guard) {
    const glm::dvec2 d = target - s.cross_hair();
    if (std::abs(d.x) <= 0.5 && std::abs(d.y) <= 0.5) return;
    const double sx = std::abs(d.x) >= 10 ? 10 : std::abs(d.x) > 0.5 ? 1 : 0;
    const double sy = std::abs(d.y) >= 10 ? 10 : std::abs(d.y) > 0.5 ? 1 : 0;
    s.move_cross_hair(d.x > 0 ? sx : -sx, d.y > 0 ? sy : -sy);
  }
  FAIL() << "the cross-hair did not reach " << target.x << ", " << target.y;
}

double angle_deg(const ProjectorCalibration& a, const ProjectorCalibration& b) {
  const double c =
      (glm::dot(a.right, b.right) + glm::dot(a.down, b.down) + glm::dot(a.forward, b.forward) - 1) /
      2;
  return std::acos(std::clamp(c, -1.0, 1.0)) / kDegree;
}

// Picks each corner (clicked 2 cm off it, snapped), aims with 0.3 px of hand noise on top of
// the whole-pixel steps, confirms.
void click_all(CalibrationSession& s, const ProjectorCalibration& c,
               const std::vector<std::pair<Vec3, std::uint32_t>>& corners, std::size_t count) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.3);
  for (std::size_t i = 0; i < count; ++i) {
    const auto& [corner, patch] = corners[i];
    const Vec3 click = corner + glm::normalize(model().patch_centroid[patch] - corner) * 0.02;
    const Vec3 snapped = snap_to_corner(model(), patch, click, 0.05);
    ASSERT_LT(glm::length(snapped - corner), 1e-12);
    s.pick(snapped, "corner " + std::to_string(i + 1));
    const glm::dvec2 aim = *c.project(corner) + glm::dvec2(noise(rng), noise(rng));
    steer(s, aim);
    s.confirm();
  }
}

TEST(CalibrationSession, ClicksOnAKnownProjectorRecoverItsCalibration) {
  const ProjectorCalibration c = truth();
  const auto corners = corners_in_view(c);
  ASSERT_GE(corners.size(), 12u);
  CalibrationSession s(kW, kH, Json{{"flux_lm", 3000}});
  click_all(s, c, corners, 5);
  EXPECT_NE(message_of([&] { (void)s.solve(); }).find("5 points; 6 or more are needed"),
            std::string::npos)
      << message_of([&] { (void)s.solve(); });
  click_all(s, c, std::vector(corners.begin() + 5, corners.end()), corners.size() - 5);
  ASSERT_EQ(s.points().size(), corners.size());
  const CalibrationSolution& solved = s.solve();
  EXPECT_TRUE(solved.intrinsics_solved);
  EXPECT_LT(solved.rms_px, 0.8);
  EXPECT_LT(glm::length(solved.calibration.position - c.position), 0.05);
  EXPECT_LT(angle_deg(solved.calibration, c), 0.5);
  EXPECT_NEAR(solved.calibration.intrinsics.fx, 520, 0.03 * 520);
  EXPECT_GT(solved.misalignment.median_px, 0);
  std::printf(
      "%zu clicked corners: RMS %.2f px, position error %.1f mm, orientation %.3f deg, "
      "fx %.1f (true 520); expected misalignment median %.2f px\n",
      corners.size(), solved.rms_px, 1e3 * glm::length(solved.calibration.position - c.position),
      angle_deg(solved.calibration, c), solved.calibration.intrinsics.fx,
      solved.misalignment.median_px);
  EXPECT_GE(s.summary().size(), 4u);  // points, RMS, uncertainty, misalignment
  // Where the solution puts a picked model point: where the true projector shows it.
  s.pick(corners[0].first);
  ASSERT_TRUE(s.predicted_pixel());
  EXPECT_LT(glm::length(*s.predicted_pixel() - *c.project(corners[0].first)), 1.5);

  const std::filesystem::path dir = std::filesystem::path(CA_BINARY_DIR) / "test-output";
  std::filesystem::create_directories(dir);
  const std::string cal = (dir / "clicked-cal.json").string(),
                    points = (dir / "clicked-points.json").string();
  std::filesystem::remove(cal);
  std::filesystem::remove(points);
  s.save(cal, points);
  const ProjectorCalibration read = load_projector_calibration(cal);
  EXPECT_LT(glm::length(read.position - solved.calibration.position), 1e-9);
  EXPECT_NEAR(read.output.flux_lm, 3000, 1e-9);
  // POINTS.json is what ca-calibrate-projector reads, and solves to the same.
  const CorrespondenceSet set = load_correspondences(points);
  ASSERT_EQ(set.points.size(), corners.size());
  EXPECT_EQ(set.points[2].name, "corner 3");
  EXPECT_LT(glm::length(solve_projector_calibration(set).calibration.position -
                        solved.calibration.position),
            1e-6);
}

TEST(CalibrationSession, HeldIntrinsicsSolveThePoseFromFourPoints) {
  const ProjectorCalibration c = truth();
  const auto corners = corners_in_view(c);
  CalibrationSession s(kW, kH, Json{{"flux_lm", 2000}}, c.intrinsics);
  EXPECT_EQ(s.points_needed(), 4);
  // Four spread corners: the image's first, last and two between.
  const std::vector<std::pair<Vec3, std::uint32_t>> four = {
      corners.front(), corners[corners.size() / 3], corners[2 * corners.size() / 3],
      corners.back()};
  click_all(s, c, four, 3);
  EXPECT_NE(
      message_of([&] { (void)s.solve(); }).find("3 points; 4 or more are needed (intrinsics held)"),
      std::string::npos)
      << message_of([&] { (void)s.solve(); });
  click_all(s, c, std::vector(four.begin() + 3, four.end()), 1);
  const CalibrationSolution& solved = s.solve();
  EXPECT_FALSE(solved.intrinsics_solved);
  EXPECT_LT(glm::length(solved.calibration.position - c.position), 0.1);
  EXPECT_LT(angle_deg(solved.calibration, c), 1.5);
}

TEST(CalibrationSession, ConfirmNeedsANewPickedPoint) {
  CalibrationSession s(kW, kH, Json{{"flux_lm", 1000}});
  EXPECT_NE(message_of([&] { (void)s.confirm(); }).find("pick a model point in the view first"),
            std::string::npos)
      << message_of([&] { (void)s.confirm(); });
  s.pick(Vec3(1, 2, 0.5), "sill");
  s.confirm();
  EXPECT_FALSE(s.picked());  // each confirm takes the pick
  s.pick(Vec3(1, 2, 0.5004));
  EXPECT_NE(
      message_of([&] { (void)s.confirm(); }).find("this model point is point 1 (sill) already"),
      std::string::npos)
      << message_of([&] { (void)s.confirm(); });
  EXPECT_NE(
      message_of([&] { (void)s.save("/tmp/unused-cal.json", ""); }).find("solve before saving"),
      std::string::npos)
      << message_of([&] { (void)s.save("/tmp/unused-cal.json", ""); });
  EXPECT_TRUE(s.remove_last());
  EXPECT_FALSE(s.remove_last());
  EXPECT_NE(message_of([&] { (void)CalibrationSession(8, 400, Json{}); }).find("outside 16x16"),
            std::string::npos)
      << message_of([&] { (void)CalibrationSession(8, 400, Json{}); });
}

TEST(CalibrationSession, ProjectorImageShowsTheCrossHairAndThePoints) {
  CalibrationSession s(kW, kH, Json{{"flux_lm", 1000}});
  s.set_cross_hair({1e6, -5});  // clamped into the image
  EXPECT_EQ(s.cross_hair(), glm::dvec2(kW - 1, 0));
  s.set_cross_hair({100, 50});
  s.pick(Vec3(0, 0, 0));
  s.confirm();
  s.move_cross_hair(200, 100);
  const Image image = s.projector_image();
  ASSERT_EQ(image.width, kW);
  auto white = [&](int x, int y) {
    return image.pixel(x, y)[0] == 255 && image.pixel(x, y)[1] == 255;
  };
  EXPECT_TRUE(white(10, 150));    // the horizontal line through row 150
  EXPECT_TRUE(white(300, 390));   // the vertical line through column 300
  EXPECT_FALSE(white(300, 150));  // its centre left dark: the aim stays visible
  EXPECT_FALSE(white(20, 20));
  EXPECT_EQ(image.pixel(100, 50)[1], 200);  // the confirmed point, green
  EXPECT_EQ(image.pixel(100, 50)[0], 40);
}

TEST(SnapToCorner, TakesTheNearestVertexWithinReach) {
  const Model& m = model();
  const std::uint32_t p = 17;
  const Vec3 corner = m.vertices[m.patch_vertices[p][1]];
  const Vec3 inward = glm::normalize(m.patch_centroid[p] - corner);
  EXPECT_EQ(snap_to_corner(m, p, corner + inward * 0.01, 0.03), corner);
  const Vec3 far = corner + inward * 0.2;
  const Vec3 kept = snap_to_corner(m, p, far, 0.001);
  EXPECT_EQ(kept, far);  // nothing within 1 mm
  EXPECT_EQ(snap_to_corner(m, p, corner + inward * 0.01, 0), corner + inward * 0.01);
}

}  // namespace
}  // namespace ca
