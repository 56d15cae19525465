// Calibration from correspondences (viewer/calibration_solver.h): accuracy against a
// maximum-likelihood solver of the test's own, the reported uncertainty against the actual
// error, and bad or degenerate input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include "common/base/error.h"
#include "common/file/json_reader.h"
#include "tests/input_error_message.h"
#include "viewer/calibration_points.h"
#include "viewer/calibration_request.h"
#include "viewer/calibration_solver.h"
#include "viewer/projector_calibration.h"

namespace ca {
namespace {

using test::message_of;
constexpr double kPi = 3.14159265358979323846;

// ---- a synthetic room and projector ----

// A box room, x east, y north, z up; rays from inside meet its walls, floor and ceiling.
struct Room {
  Vec3 lo{0, 0, 0}, hi{5, 4.5, 2.8};

  Vec3 hit(const Vec3& from, const Vec3& dir) const {
    double t = 1e30;
    for (int a = 0; a < 3; ++a) {
      if (dir[a] > 0) t = std::min(t, (hi[a] - from[a]) / dir[a]);
      if (dir[a] < 0) t = std::min(t, (lo[a] - from[a]) / dir[a]);
    }
    return from + t * dir;
  }
};

// Rotation about a unit axis by `angle` (Rodrigues), applied to v.
Vec3 rotate(const Vec3& v, const Vec3& axis, double angle) {
  return v * std::cos(angle) + glm::cross(axis, v) * std::sin(angle) +
         axis * glm::dot(axis, v) * (1 - std::cos(angle));
}

// The angle between two orientations (their frames), degrees.
double angle_between_deg(const ProjectorCalibration& a, const ProjectorCalibration& b) {
  // trace(R_a R_bᵀ) = Σ over axes of dot products.
  const double tr =
      glm::dot(a.right, b.right) + glm::dot(a.down, b.down) + glm::dot(a.forward, b.forward);
  return std::acos(std::clamp((tr - 1) / 2, -1.0, 1.0)) * 180 / kPi;
}

// A random projector 1920 × 1080 near the south wall, under the ceiling, looking across the
// room and down at the far wall's foot, with a lens shift (cy below the centre).
ProjectorCalibration random_projector(std::mt19937& rng, const Room& room) {
  std::uniform_real_distribution<double> u(0, 1);
  ProjectorCalibration c;
  c.intrinsics = {1920, 1080, 0, 0, 0, 0};
  const double f = 1300 + 900 * u(rng);
  c.intrinsics.fx = c.intrinsics.fy = f;
  c.intrinsics.cx = 959.5 + 60 * (u(rng) - 0.5);
  c.intrinsics.cy = 540 + 400 * u(rng);
  c.position = {0.8 + 3.4 * u(rng), 0.3 + 0.8 * u(rng), 1.9 + 0.7 * u(rng)};
  const Vec3 target{0.3 + 4.4 * u(rng), room.hi.y, 0.6 * u(rng)};
  c.forward = glm::normalize(target - c.position);
  const Vec3 right = glm::normalize(glm::cross(c.forward, Vec3(0, 0, 1)));
  c.right = rotate(right, c.forward, (u(rng) - 0.5) * 10 * kPi / 180);  // a few degrees roll
  c.down = glm::cross(c.forward, c.right);
  return c;
}

// The model point a projector pixel lights.
Vec3 lit_point(const ProjectorCalibration& c, const Room& room, const glm::dvec2& pixel) {
  return room.hit(c.position, c.direction(*c.normalised(pixel)));
}

// n correspondences of `truth`: random pixels, their model points, the pixels with Gaussian
// noise (per coordinate). `fixed`: hold the intrinsics (and distortion) as true.
CorrespondenceSet correspondences(const ProjectorCalibration& truth, const Room& room, int n,
                                  double noise_px, bool fixed, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> noise(0, noise_px);
  CorrespondenceSet set;
  set.file = "synthetic.json";
  set.loc = {set.file, 0};
  set.width = truth.intrinsics.width;
  set.height = truth.intrinsics.height;
  if (fixed) {
    set.intrinsics = truth.intrinsics;
    set.distortion = truth.distortion;
  }
  for (int i = 0; i < n; ++i) {
    const glm::dvec2 pixel((set.width - 1) * u(rng), (set.height - 1) * u(rng));
    Correspondence p;
    p.world = lit_point(truth, room, pixel);
    p.pixel = pixel + glm::dvec2(noise(rng), noise(rng));
    p.pixel = glm::clamp(p.pixel, glm::dvec2(-0.5), glm::dvec2(set.width - 0.5, set.height - 0.5));
    p.index = i + 1;
    p.loc = {set.file, i + 3};
    set.points.push_back(p);
  }
  return set;
}

// RMS distance of the model points off their best plane, relative to their spread: small for
// a set on one wall (the tool refuses those with free intrinsics).
bool spread_off_one_plane(const CorrespondenceSet& set) {
  Vec3 mean(0);
  for (const auto& p : set.points) mean += p.world / double(set.points.size());
  glm::dmat3 m(0.0);
  for (const auto& p : set.points) {
    const Vec3 d = p.world - mean;
    m += glm::outerProduct(d, d);
  }
  // The smallest eigenvalue over the largest, by the characteristic polynomial's bounds:
  // det / (trace · ½(trace² − trace(m²))) is small exactly when one eigenvalue is.
  const double tr = m[0][0] + m[1][1] + m[2][2];
  const glm::dmat3 m2 = m * m;
  const double pair_sum = 0.5 * (tr * tr - (m2[0][0] + m2[1][1] + m2[2][2]));
  const double smallest_approx = glm::determinant(m) / pair_sum;  // ≈ λ_min when it is small
  return smallest_approx > 0.03 * 0.03 * tr;  // off-plane RMS above 3 % of the spread
}

// ---- the maximum-likelihood reference: Gauss–Newton on the reprojection error ----

// Parameters: a small rotation ω (applied as R = exp(ω)·R₀), the position, and, with free
// intrinsics, f (fx = fy), cx, cy. No distortion (the synthetic projectors have none).
struct MlModel {
  ProjectorCalibration start;
  bool intrinsics = false;
  int count() const { return intrinsics ? 9 : 6; }

  ProjectorCalibration at(const std::vector<double>& x) const {
    ProjectorCalibration c = start;
    const Vec3 w(x[0], x[1], x[2]);
    const double angle = glm::length(w);
    if (angle > 0) {
      const Vec3 axis = w / angle;
      c.right = rotate(start.right, axis, angle);
      c.down = rotate(start.down, axis, angle);
      c.forward = rotate(start.forward, axis, angle);
    }
    c.position = start.position + Vec3(x[3], x[4], x[5]);
    if (intrinsics) {
      c.intrinsics.fx = c.intrinsics.fy = start.intrinsics.fx + x[6];
      c.intrinsics.cx = start.intrinsics.cx + x[7];
      c.intrinsics.cy = start.intrinsics.cy + x[8];
    }
    return c;
  }
};

std::vector<double> residual_vector(const ProjectorCalibration& c, const CorrespondenceSet& set) {
  std::vector<double> r;
  for (const auto& p : set.points) {
    const glm::dvec2 q = c.project(p.world).value_or(glm::dvec2(1e6));
    r.push_back(p.pixel.x - q.x);
    r.push_back(p.pixel.y - q.y);
  }
  return r;
}

// Solves A x = b (A symmetric positive definite, small) by Gaussian elimination with pivoting.
std::vector<double> solve_linear(std::vector<std::vector<double>> a, std::vector<double> b) {
  const std::size_t n = b.size();
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t piv = k;
    for (std::size_t i = k + 1; i < n; ++i)
      if (std::abs(a[i][k]) > std::abs(a[piv][k])) piv = i;
    std::swap(a[k], a[piv]);
    std::swap(b[k], b[piv]);
    for (std::size_t i = k + 1; i < n; ++i) {
      const double f = a[i][k] / a[k][k];
      for (std::size_t j = k; j < n; ++j) a[i][j] -= f * a[k][j];
      b[i] -= f * b[k];
    }
  }
  std::vector<double> x(n);
  for (std::size_t k = n; k-- > 0;) {
    double s = b[k];
    for (std::size_t j = k + 1; j < n; ++j) s -= a[k][j] * x[j];
    x[k] = s / a[k][k];
  }
  return x;
}

// Gauss–Newton from the true calibration (numerical Jacobian, scaled parameters): the
// maximum-likelihood estimate for Gaussian pixel noise, the error no solver can beat on
// these points.
ProjectorCalibration ml_estimate(const ProjectorCalibration& truth, const CorrespondenceSet& set,
                                 bool intrinsics) {
  MlModel model{truth, intrinsics};
  const int p = model.count();
  std::vector<double> x(static_cast<std::size_t>(p), 0.0);
  const double step[9] = {1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-3, 1e-3, 1e-3};
  for (int iteration = 0; iteration < 12; ++iteration) {
    const std::vector<double> r = residual_vector(model.at(x), set);
    std::vector<std::vector<double>> jac(static_cast<std::size_t>(p));
    for (int k = 0; k < p; ++k) {
      std::vector<double> xp = x, xm = x;
      xp[k] += step[k];
      xm[k] -= step[k];
      const std::vector<double> rp = residual_vector(model.at(xp), set),
                                rm = residual_vector(model.at(xm), set);
      for (std::size_t i = 0; i < r.size(); ++i)
        jac[k].push_back(-(rp[i] - rm[i]) / (2 * step[k]));  // ∂(prediction)/∂x_k
    }
    std::vector<std::vector<double>> a(p, std::vector<double>(p, 0.0));
    std::vector<double> b(p, 0.0);
    for (int i = 0; i < p; ++i) {
      for (int j = 0; j < p; ++j)
        for (std::size_t k = 0; k < r.size(); ++k) a[i][j] += jac[i][k] * jac[j][k];
      for (std::size_t k = 0; k < r.size(); ++k) b[i] += jac[i][k] * r[k];
    }
    const std::vector<double> dx = solve_linear(a, b);
    for (int k = 0; k < p; ++k) x[k] += dx[k];
  }
  return model.at(x);
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

struct Errors {
  std::vector<double> position_m, orientation_deg, fx_rel;
  void add(const ProjectorCalibration& est, const ProjectorCalibration& truth) {
    position_m.push_back(glm::length(est.position - truth.position));
    orientation_deg.push_back(angle_between_deg(est, truth));
    fx_rel.push_back(std::abs(est.intrinsics.fx - truth.intrinsics.fx) / truth.intrinsics.fx);
  }
};

struct Trial {
  Errors tool, ml;
  int consistent_position = 0, consistent_orientation = 0, consistent_fx = 0, poses = 0;
  std::vector<double> check_misalignment_px;
  int check_consistent = 0, checks = 0;
};

// 100 random projectors, n points each with 0.5 px noise: the tool's and the ML errors, and
// how often the actual error is below 3 × the reported uncertainty.
Trial run_trial(int n, bool fixed, unsigned seed) {
  std::mt19937 rng(seed);
  const Room room;
  Trial t;
  std::uniform_real_distribution<double> u(0, 1);
  while (t.poses < 100) {
    const ProjectorCalibration truth = random_projector(rng, room);
    const CorrespondenceSet set = correspondences(truth, room, n, 0.5, fixed, rng);
    if (!fixed && !spread_off_one_plane(set)) continue;  // refused, rightly: see below
    const CalibrationSolution s = solve_projector_calibration(set);
    const ProjectorCalibration ml = ml_estimate(truth, set, !fixed);
    t.tool.add(s.calibration, truth);
    t.ml.add(ml, truth);
    ++t.poses;
    t.consistent_position += t.tool.position_m.back() < 3 * s.uncertainty.position_m;
    t.consistent_orientation += t.tool.orientation_deg.back() < 3 * s.uncertainty.orientation_deg;
    t.consistent_fx += fixed || t.tool.fx_rel.back() < 3 * s.uncertainty.fx_rel;
    for (int k = 0; k < 10; ++k) {  // check points elsewhere in the image
      const Vec3 x = lit_point(truth, room, {1919 * u(rng), 1079 * u(rng)});
      const glm::dvec2 at_truth = *truth.project(x), at_est = *s.calibration.project(x);
      const double actual = glm::length(at_est - at_truth);
      const double predicted = s.expected_misalignment_px(at_est, s.calibration.to_projector(x).z);
      t.check_misalignment_px.push_back(actual);
      t.check_consistent += actual < 3 * predicted;
      ++t.checks;
    }
  }
  return t;
}

void expect_near_ml(const std::vector<double>& tool, const std::vector<double>& ml,
                    const char* what) {
  for (double q : {0.5, 0.95}) {
    const double a = quantile(tool, q), b = quantile(ml, q);
    std::cout << what << " q" << q << ": tool " << a << ", maximum likelihood " << b << "\n";
    EXPECT_LE(a, 1.5 * b) << what << " at quantile " << q;
  }
}

TEST(CalibrationSolver, PoseFromEightPointsIsWithinOneAndAHalfOfMaximumLikelihood) {
  const Trial t = run_trial(8, true, 11);
  expect_near_ml(t.tool.position_m, t.ml.position_m, "position m");
  expect_near_ml(t.tool.orientation_deg, t.ml.orientation_deg, "orientation deg");
  std::cout << "check points: misalignment median " << quantile(t.check_misalignment_px, 0.5)
            << " px, p95 " << quantile(t.check_misalignment_px, 0.95) << " px\n";
  EXPECT_GE(t.consistent_position, 95);
  EXPECT_GE(t.consistent_orientation, 95);
  EXPECT_GE(t.check_consistent, 0.95 * t.checks);
}

TEST(CalibrationSolver, IntrinsicsAndPoseFromTwelvePointsAreWithinOneAndAHalfOfMaximumLikelihood) {
  const Trial t = run_trial(12, false, 12);
  expect_near_ml(t.tool.position_m, t.ml.position_m, "position m");
  expect_near_ml(t.tool.orientation_deg, t.ml.orientation_deg, "orientation deg");
  expect_near_ml(t.tool.fx_rel, t.ml.fx_rel, "fx relative");
  std::cout << "check points: misalignment median " << quantile(t.check_misalignment_px, 0.5)
            << " px, p95 " << quantile(t.check_misalignment_px, 0.95) << " px\n";
  EXPECT_GE(t.consistent_position, 95);
  EXPECT_GE(t.consistent_orientation, 95);
  EXPECT_GE(t.consistent_fx, 95);
  EXPECT_GE(t.check_consistent, 0.95 * t.checks);
}

// ---- the file, and bad or degenerate input ----

std::string json_number(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// POINTS.json text for a set, point i on line i + 2; `extra` goes after "resolution" on
// the first line (e.g. "\"intrinsics\": {...}, ").
std::string points_text(const CorrespondenceSet& set, const std::string& extra = "") {
  std::ostringstream s;
  s << "{\"resolution\": [" << set.width << ", " << set.height << "], " << extra
    << "\"output\": {\"flux_lm\": 2500},\n\"points\": [\n";
  for (std::size_t i = 0; i < set.points.size(); ++i) {
    const Correspondence& p = set.points[i];
    s << "  {\"world\": [" << json_number(p.world.x) << ", " << json_number(p.world.y) << ", "
      << json_number(p.world.z) << "], \"pixel\": [" << json_number(p.pixel.x) << ", "
      << json_number(p.pixel.y) << "]}" << (i + 1 < set.points.size() ? "," : "") << "\n";
  }
  s << "]}\n";
  return s.str();
}

std::string intrinsics_text(const PinholeIntrinsics& k) {
  return "\"intrinsics\": {\"fx\": " + json_number(k.fx) + ", \"fy\": " + json_number(k.fy) +
         ", \"cx\": " + json_number(k.cx) + ", \"cy\": " + json_number(k.cy) + "}, ";
}

CorrespondenceSet parse_points(const std::string& text) {
  const JsonDocument doc("points.json", text);
  return parse_correspondences(doc);
}

std::string solve_message(const std::string& text) {
  return message_of([&] { solve_projector_calibration(parse_points(text)); });
}

// A room projector and 12 points off one plane (drawn until they are).
struct Example {
  ProjectorCalibration truth;
  CorrespondenceSet set;
};
Example example(int n, double noise_px, unsigned seed) {
  std::mt19937 rng(seed);
  const Room room;
  for (;;) {
    Example e;
    e.truth = random_projector(rng, room);
    e.set = correspondences(e.truth, room, n, noise_px, false, rng);
    if (spread_off_one_plane(e.set)) return e;
  }
}

TEST(CalibrationPoints, BadInputNamesTheFileAndTheLine) {
  const Example e = example(8, 0.5, 1);
  const std::string good = points_text(e.set);
  // The third point (line 5) with a NaN (Python's json writes it; it is not JSON).
  std::string nan = good;
  const std::size_t line5 = nan.find("  {", nan.find("  {", nan.find("  {") + 1) + 1);
  nan.replace(nan.find("[", nan.find("pixel", line5)) + 1, 1, "NaN, 1");
  EXPECT_NE(solve_message(nan).find("points.json:5:"), std::string::npos) << solve_message(nan);
  std::string null = good;
  null.replace(null.find("[", null.find("world", line5)) + 1, 0, "null, ");
  EXPECT_NE(solve_message(null).find("points.json:5:"), std::string::npos) << solve_message(null);
  // A model point clicked twice.
  CorrespondenceSet twice = e.set;
  twice.points[5].world = twice.points[1].world;
  const std::string dup = solve_message(points_text(twice));
  EXPECT_NE(dup.find("points.json:8: point 6 is the same model point as point 2 (line 4)"),
            std::string::npos)
      << dup;
  // A pixel outside the image.
  CorrespondenceSet outside = e.set;
  outside.points[0].pixel.x = 1920.2;
  const std::string out = solve_message(points_text(outside));
  EXPECT_NE(out.find("points.json:3: point 1: pixel (1920.2"), std::string::npos) << out;
  EXPECT_NE(solve_message(points_text(e.set, "\"distortion\": [0, 0, 0, 0, 0], "))
                .find("goes with \"intrinsics\""),
            std::string::npos);
  EXPECT_NE(solve_message(points_text(e.set, "\"pionts\": [], ")).find("unknown field \"pionts\""),
            std::string::npos);
}

TEST(CalibrationSolver, TooFewCollinearOrCoplanarPointsAreRefused) {
  const Example e = example(8, 0.5, 2);
  CorrespondenceSet five = e.set;
  five.points.resize(5);
  EXPECT_NE(solve_message(points_text(five))
                .find("5 points; solving the intrinsics and the pose "
                      "needs at least 6"),
            std::string::npos);
  CorrespondenceSet three = e.set;
  three.points.resize(3);
  EXPECT_NE(solve_message(points_text(three, intrinsics_text(e.truth.intrinsics)))
                .find("3 points; solving the pose needs at least 4"),
            std::string::npos);
  // Points between two of them: one line.
  CorrespondenceSet line = e.set;
  for (std::size_t i = 0; i < line.points.size(); ++i) {
    const double t = static_cast<double>(i) / static_cast<double>(line.points.size() - 1);
    line.points[i].world =
        e.set.points[0].world + t * (e.set.points[1].world - e.set.points[0].world);
    line.points[i].pixel = *e.truth.project(line.points[i].world);
  }
  EXPECT_NE(solve_message(points_text(line, intrinsics_text(e.truth.intrinsics)))
                .find("the points lie on one line"),
            std::string::npos);
  // Points on the far wall only: the intrinsics are refused, the pose is solved.
  CorrespondenceSet wall = e.set;
  const Room room;
  for (Correspondence& p : wall.points) {  // the rays of the same pixels, to the far wall's plane
    const Vec3 d = e.truth.direction(*e.truth.normalised(p.pixel));
    p.world = e.truth.position + d * ((room.hi.y - e.truth.position.y) / d.y);
  }
  EXPECT_NE(solve_message(points_text(wall)).find("the points lie in one plane"),
            std::string::npos);
  EXPECT_EQ(solve_message(points_text(wall, intrinsics_text(e.truth.intrinsics))), "(no error)");
}

TEST(CalibrationSolver, PointBehindTheProjectorIsNamed) {
  Example e = example(9, 0.5, 3);
  // Point 9 (line 11): a model point behind the projector, with a pixel in the image.
  e.set.points[8].world = e.truth.position - 1.5 * e.truth.forward + 0.2 * e.truth.right;
  const std::string m = solve_message(points_text(e.set, intrinsics_text(e.truth.intrinsics)));
  EXPECT_NE(m.find("points.json:11: point 9 is behind the projector"), std::string::npos) << m;
}

TEST(CalibrationSolver, OutlierIsWarnedWithItsLine) {
  Example e = example(20, 0.5, 4);
  e.set.points[6].pixel += glm::dvec2(25, -20);  // point 7, line 9: clicked on the wrong corner
  const CalibrationSolution s = solve_projector_calibration(
      parse_points(points_text(e.set, intrinsics_text(e.truth.intrinsics))));
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_NE(s.warnings[0].find("points.json:9: point 7 is"), std::string::npos) << s.warnings[0];
  EXPECT_NE(s.warnings[0].find("more than 3 × the RMS"), std::string::npos);
  for (std::size_t i = 1; i < s.warnings.size(); ++i)
    EXPECT_EQ(s.warnings[i].find("point"), std::string::npos) << s.warnings[i];
}

TEST(CalibrationSolver, RadialDistortionIsSolvedFromManyPoints) {
  std::mt19937 rng(6);
  const Room room;
  for (double k1 : {-0.08, 0.05}) {
    ProjectorCalibration truth;
    CorrespondenceSet set;
    do {
      truth = random_projector(rng, room);
      truth.distortion.k1 = k1;
      set = correspondences(truth, room, 40, 0.3, false, rng);
    } while (!spread_off_one_plane(set));
    const CalibrationSolution s = solve_projector_calibration(set);
    EXPECT_EQ(s.radial_terms, 2);
    EXPECT_NEAR(s.calibration.distortion.k1, k1, 0.02);
    EXPECT_LT(s.rms_px, 0.5);
    EXPECT_NEAR(s.calibration.intrinsics.fx / truth.intrinsics.fx, 1, 0.02);
  }
}

TEST(CalibrationSolver, FewPointsAskForMoreWhereTheImageIsPoorlyFixed) {
  Example few = example(6, 0.5, 7);
  const CorrespondenceSet few_set =
      parse_points(points_text(few.set, intrinsics_text(few.truth.intrinsics)));
  const CalibrationSolution s = solve_projector_calibration(few_set);
  Example many = example(80, 0.5, 7);
  const CalibrationSolution m = solve_projector_calibration(
      parse_points(points_text(many.set, intrinsics_text(many.truth.intrinsics))));
  EXPECT_FALSE(s.misalignment.more_points_near.empty()) << s.misalignment.max_px;
  EXPECT_TRUE(m.misalignment.more_points_near.empty()) << m.misalignment.max_px;
  EXPECT_GT(s.misalignment.median_px, 2 * m.misalignment.median_px);
  // The worst area first.
  const auto& near = s.misalignment.more_points_near;
  ASSERT_FALSE(near.empty());
  EXPECT_EQ(s.expected_misalignment_px(near[0], s.misalignment.depth_m), s.misalignment.max_px);
  // The picture of it: red where more points are needed, the clicked points white.
  const Image map = misalignment_image(s, few_set);
  ASSERT_EQ(map.width, 1920);
  const std::uint8_t* worst = map.pixel(int(near[0].x), int(near[0].y));
  EXPECT_GT(worst[0], 150);
  EXPECT_LT(worst[1], 100);
  const glm::dvec2 clicked = few_set.points[0].pixel;
  const std::uint8_t* cross = map.pixel(int(std::lround(clicked.x)), int(std::lround(clicked.y)));
  EXPECT_EQ(cross[0] + cross[1] + cross[2], 3 * 255);
}

TEST(CalibrateProjector, WritesACalibrationTheViewerReadsAndNothingOnBadInput) {
  const std::filesystem::path dir =
      std::filesystem::path(CA_BINARY_DIR) / "test-output" / "calibrate-projector";
  std::filesystem::create_directories(dir);
  const Example e = example(12, 0.5, 8);
  { std::ofstream(dir / "points.json") << points_text(e.set); }
  CalibrateRequest request;
  request.points = (dir / "points.json").string();
  request.out = (dir / "cal.json").string();
  std::ostringstream log;
  const CalibrationSolution s = run_calibrate_projector(request, &log);
  EXPECT_NE(log.str().find("reprojection RMS"), std::string::npos) << log.str();
  const ProjectorCalibration c = load_projector_calibration(request.out);
  EXPECT_DOUBLE_EQ(c.intrinsics.fx, s.calibration.intrinsics.fx);
  EXPECT_DOUBLE_EQ(c.output.flux_lm, 2500);
  for (const Correspondence& p : e.set.points)
    EXPECT_LT(glm::length(*c.project(p.world) - *s.calibration.project(p.world)), 1e-6);
  const JsonDocument written(request.out);
  const Json& j = written.root().json();
  EXPECT_DOUBLE_EQ(j["reprojection_rms_px"].get<double>(), s.rms_px);
  EXPECT_EQ(j["residuals"].size(), 12u);
  EXPECT_TRUE(j["uncertainty"].contains("position_m"));
  EXPECT_TRUE(j["misalignment_px"].contains("grid"));
  // Bad input: no file, and no temporary left.
  CorrespondenceSet bad = e.set;
  bad.points[2].world = bad.points[0].world;
  { std::ofstream(dir / "bad.json") << points_text(bad); }
  request.points = (dir / "bad.json").string();
  request.out = (dir / "never.json").string();
  EXPECT_NE(message_of([&] { run_calibrate_projector(request, nullptr); }).find("bad.json:5:"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(request.out));
}

}  // namespace
}  // namespace ca
