#include "viewer/calibration_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "common/base/messages.h"

namespace ca {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMinPointsPose = 4, kMinPointsIntrinsics = 6;
constexpr int kPointsForK1 = 15, kPointsForK2 = 30;
constexpr double kClickVariancePx2 = 1.0 / 12;  // whole-pixel cross-hair positions

// Which parameters are free, and where they sit among cv::projectPoints' Jacobian columns:
// rvec 0..2, tvec 3..5, fx 6, fy 7, cx 8, cy 9, k1 10, k2 11, p1 12, p2 13, k3 14.
struct FreeParameters {
  bool intrinsics = false;
  int radial = 0;
  int count() const { return 6 + (intrinsics ? 3 + radial : 0); }
};

// A solution in the frame of the points' centroid.
struct Geometry {
  cv::Matx33d k = cv::Matx33d::eye();
  cv::Mat dist = cv::Mat::zeros(1, 5, CV_64F);
  cv::Vec3d rvec, tvec;
};

std::vector<cv::Point3d> centred_world(const CorrespondenceSet& set, const Vec3& origin) {
  std::vector<cv::Point3d> w;
  for (const Correspondence& p : set.points) {
    const Vec3 c = p.world - origin;
    w.emplace_back(c.x, c.y, c.z);
  }
  return w;
}

std::vector<cv::Point2d> pixels(const CorrespondenceSet& set) {
  std::vector<cv::Point2d> px;
  for (const Correspondence& p : set.points) px.emplace_back(p.pixel.x, p.pixel.y);
  return px;
}

// ---- degenerate sets ----

// Singular values of the centred points, as RMS spreads along the principal axes.
cv::Mat spreads(const cv::Mat& centred) {
  cv::Mat w;
  cv::SVD::compute(centred / std::sqrt(static_cast<double>(centred.rows)), w, cv::SVD::NO_UV);
  return w;
}

void check_geometry(const CorrespondenceSet& set, bool free_intrinsics,
                    std::vector<std::string>* warnings) {
  const int n = static_cast<int>(set.points.size());
  const int needed = free_intrinsics ? kMinPointsIntrinsics : kMinPointsPose;
  if (n < needed)
    throw InputError(
        set.loc,
        std::to_string(n) + " point" + (n == 1 ? "" : "s") + "; " +
            (free_intrinsics ? "solving the intrinsics and the pose needs at least 6 points not "
                               "in one plane (or give \"intrinsics\" to hold the lens and solve "
                               "the pose from 4)"
                             : "solving the pose needs at least 4 points"));
  cv::Mat world(n, 3, CV_64F), image(n, 2, CV_64F);
  Vec3 mean_w(0);
  glm::dvec2 mean_p(0);
  for (const Correspondence& p : set.points) {
    mean_w += p.world / double(n);
    mean_p += p.pixel / double(n);
  }
  for (int i = 0; i < n; ++i) {
    const Vec3 w = set.points[i].world - mean_w;
    const glm::dvec2 q = set.points[i].pixel - mean_p;
    world.at<double>(i, 0) = w.x;
    world.at<double>(i, 1) = w.y;
    world.at<double>(i, 2) = w.z;
    image.at<double>(i, 0) = q.x;
    image.at<double>(i, 1) = q.y;
  }
  const cv::Mat sw = spreads(world), sp = spreads(image);
  const double s1 = sw.at<double>(0), s2 = sw.at<double>(1), s3 = sw.at<double>(2);
  constexpr double kRefuse = 1e-3, kWarn = 0.05;
  if (!(s2 > kRefuse * s1) || !(sp.at<double>(1) > kRefuse * sp.at<double>(0)))
    throw InputError(set.loc,
                     "the points lie on one line (in the model or in the image), which leaves "
                     "the projector free to turn about it; click points spread over the room");
  if (free_intrinsics && !(s3 > 1e-2 * s1))
    throw InputError(set.loc,
                     "the points lie in one plane (off it by " + format_number(s3 * 100, 2) +
                         " cm RMS), which cannot fix the intrinsics; add points off that plane "
                         "(another wall, the floor, a window reveal) or give \"intrinsics\"");
  if (s2 < kWarn * s1)
    warnings->push_back("the points lie nearly on one line (" + format_number(s2 * 100, 2) +
                        " cm off it RMS); the pose is poorly fixed about it");
  if (free_intrinsics && s3 < kWarn * s1)
    warnings->push_back("the points lie nearly in one plane (" + format_number(s3 * 100, 2) +
                        " cm off it RMS); the focal length is poorly fixed");
}

// ---- the solve ----

cv::Matx33d rotation(const cv::Vec3d& rvec) {
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  return r;
}

// The projection centre of OpenCV's pose: −Rᵀ t.
cv::Vec3d centre_of(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  return -(rotation(rvec).t() * tvec);
}

cv::Matx33d camera_matrix(const PinholeIntrinsics& k) {
  return {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
}

cv::Mat dist_coeffs(const LensDistortion& d) {
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
}

cv::TermCriteria tight() { return {cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-14}; }

double rms_of(const Geometry& g, const std::vector<cv::Point3d>& world,
              const std::vector<cv::Point2d>& px);
bool all_in_front(const Geometry& g, const std::vector<cv::Point3d>& world);

// The pose for given intrinsics: SQPnP (a global minimum of the reprojection error) and
// EPnP, the better fit with every point in front (either may throw on unusual sets).
bool initial_pose(const std::vector<cv::Point3d>& world, const std::vector<cv::Point2d>& px,
                  const cv::Matx33d& k, const cv::Mat& dist, cv::Mat& rvec, cv::Mat& tvec) {
  bool found = false, best_in_front = false;
  double best_rms = std::numeric_limits<double>::infinity();
  for (const int method : {cv::SOLVEPNP_SQPNP, cv::SOLVEPNP_EPNP}) {
    cv::Mat r, t;
    try {
      if (!cv::solvePnP(world, px, k, dist, r, t, false, method)) continue;
    } catch (const cv::Exception&) {
      continue;
    }
    Geometry g;
    g.k = k;
    g.dist = dist;
    g.rvec = cv::Vec3d(r);
    g.tvec = cv::Vec3d(t);
    const double rms = rms_of(g, world, px);
    const bool in_front = all_in_front(g, world);
    if (!std::isfinite(rms)) continue;
    if (!found || (in_front && !best_in_front) || (in_front == best_in_front && rms < best_rms)) {
      found = true;
      best_in_front = in_front;
      best_rms = rms;
      r.copyTo(rvec);
      t.copyTo(tvec);
    }
  }
  return found;
}

Geometry solve_pose(const std::vector<cv::Point3d>& world, const std::vector<cv::Point2d>& px,
                    const PinholeIntrinsics& k, const LensDistortion& d) {
  Geometry g;
  g.k = camera_matrix(k);
  g.dist = dist_coeffs(d);
  cv::Mat rvec, tvec;
  if (!initial_pose(world, px, g.k, g.dist, rvec, tvec))
    throw InternalError("cv::solvePnP (SQPnP, EPnP) found no pose");
  cv::solvePnPRefineLM(world, px, g.k, g.dist, rvec, tvec, tight());
  g.rvec = cv::Vec3d(rvec);
  g.tvec = cv::Vec3d(tvec);
  return g;
}

// The direct linear transform (Hartley-normalised) of ≥ 6 points not in one plane: the 3 × 4
// projection matrix, split into K (square pixels taken as the mean of fx and fy) by an RQ
// decomposition. Only a seed for the joint fit.
cv::Matx33d dlt_intrinsics(const std::vector<cv::Point3d>& world,
                           const std::vector<cv::Point2d>& px) {
  const int n = static_cast<int>(world.size());
  double ws = 0, ps = 0;
  cv::Point2d pm(0, 0);
  for (const auto& p : px) pm += p / n;
  for (int i = 0; i < n; ++i) {
    ws += cv::norm(world[i]) / n;  // world is already centred
    ps += cv::norm(px[i] - pm) / n;
  }
  const double wk = std::sqrt(3.0) / ws, pk = std::sqrt(2.0) / ps;
  cv::Mat a = cv::Mat::zeros(2 * n, 12, CV_64F);
  for (int i = 0; i < n; ++i) {
    const double x[4] = {world[i].x * wk, world[i].y * wk, world[i].z * wk, 1};
    const double u = (px[i].x - pm.x) * pk, v = (px[i].y - pm.y) * pk;
    for (int j = 0; j < 4; ++j) {
      a.at<double>(2 * i, j) = x[j];
      a.at<double>(2 * i, 8 + j) = -u * x[j];
      a.at<double>(2 * i + 1, 4 + j) = x[j];
      a.at<double>(2 * i + 1, 8 + j) = -v * x[j];
    }
  }
  cv::Mat w, u, vt;
  cv::SVD::compute(a, w, u, vt, cv::SVD::FULL_UV);
  cv::Matx34d pn;
  for (int j = 0; j < 12; ++j) pn(j / 4, j % 4) = vt.at<double>(11, j);
  // Undo the normalisations: P = T_p⁻¹ · Pn · T_w.
  const cv::Matx33d tp_inv(1 / pk, 0, pm.x, 0, 1 / pk, pm.y, 0, 0, 1);
  const cv::Matx44d tw(wk, 0, 0, 0, 0, wk, 0, 0, 0, 0, wk, 0, 0, 0, 0, 1);
  cv::Matx34d p = tp_inv * pn * tw;
  cv::Matx33d m = p.get_minor<3, 3>(0, 0);
  if (cv::determinant(m) < 0) m = -m;
  // RQ by Gram–Schmidt from the last row up: m = K·R.
  const cv::Vec3d m1(m(0, 0), m(0, 1), m(0, 2)), m2(m(1, 0), m(1, 1), m(1, 2)),
      m3(m(2, 0), m(2, 1), m(2, 2));
  const double k33 = cv::norm(m3);
  const cv::Vec3d r3 = m3 / k33;
  const double k23 = m2.dot(r3);
  const cv::Vec3d q2 = m2 - k23 * r3;
  const double k22 = cv::norm(q2);
  const cv::Vec3d r2 = q2 / k22;
  const double k13 = m1.dot(r3), k12 = m1.dot(r2);
  const double k11 = cv::norm(m1 - k13 * r3 - k12 * r2);
  const double f = 0.5 * (k11 + k22) / k33;
  return {f, 0, k13 / k33, 0, f, k23 / k33, 0, 0, 1};
}

// The reprojection error of pose, f (square pixels), principal point and radial terms, with
// cv::projectPoints' Jacobian. Parameters: rvec, tvec, f, cx, cy, k1.., as FreeParameters
// orders them.
class ReprojectionError {
 public:
  ReprojectionError(const std::vector<cv::Point3d>& world, const std::vector<cv::Point2d>& px,
                    int radial, double scale)
      : world_(world), px_(px), radial_(radial), scale_(scale) {}

  // f, cx and cy are in units of `scale` (the image width) so that every parameter is of
  // order one: OpenCV's LM damps all alike.
  static Geometry geometry(const cv::Mat& p, double scale) {
    const double* x = p.ptr<double>();
    Geometry g;
    g.rvec = {x[0], x[1], x[2]};
    g.tvec = {x[3], x[4], x[5]};
    g.k = cv::Matx33d(x[6] * scale, 0, x[7] * scale, 0, x[6] * scale, x[8] * scale, 0, 0, 1);
    for (int r = 0; r + 9 < p.rows * p.cols; ++r) g.dist.at<double>(r) = x[9 + r];
    return g;
  }

  bool compute(cv::InputArray param, cv::OutputArray err, cv::OutputArray jac) const {
    const Geometry g = geometry(param.getMat(), scale_);
    std::vector<cv::Point2d> projected;
    cv::Mat full;
    cv::projectPoints(world_, g.rvec, g.tvec, g.k, g.dist, projected, full);
    const int n = static_cast<int>(world_.size());
    err.create(2 * n, 1, CV_64F);
    cv::Mat e = err.getMat();
    for (int i = 0; i < n; ++i) {
      e.at<double>(2 * i) = projected[i].x - px_[i].x;
      e.at<double>(2 * i + 1) = projected[i].y - px_[i].y;
    }
    if (jac.needed()) {
      const FreeParameters free{true, radial_};
      jac.create(2 * n, free.count(), CV_64F);
      cv::Mat j = jac.getMat();
      free_jacobian_columns(full, g, free).copyTo(j);
      j.colRange(6, 9) *= scale_;
    }
    return true;
  }

  // The free parameters' columns of cv::projectPoints' full Jacobian.
  static cv::Mat free_jacobian_columns(const cv::Mat& full, const Geometry& g,
                                       const FreeParameters& free) {
    cv::Mat j(full.rows, free.count(), CV_64F);
    for (int c = 0; c < 6; ++c) full.col(c).copyTo(j.col(c));
    if (free.intrinsics) {
      // Square pixels: fx and fy move together, in the ratio they have.
      cv::Mat f = full.col(6) + full.col(7) * (g.k(1, 1) / g.k(0, 0));
      f.copyTo(j.col(6));
      full.col(8).copyTo(j.col(7));
      full.col(9).copyTo(j.col(8));
      for (int r = 0; r < free.radial; ++r) full.col(10 + r).copyTo(j.col(9 + r));
    }
    return j;
  }

 private:
  const std::vector<cv::Point3d>& world_;
  const std::vector<cv::Point2d>& px_;
  int radial_;
  double scale_;
};

double rms_of(const Geometry& g, const std::vector<cv::Point3d>& world,
              const std::vector<cv::Point2d>& px) {
  std::vector<cv::Point2d> projected;
  cv::projectPoints(world, g.rvec, g.tvec, g.k, g.dist, projected);
  double sum = 0;
  for (std::size_t i = 0; i < px.size(); ++i) {
    const cv::Point2d d = projected[i] - px[i];
    sum += d.dot(d);
  }
  return std::sqrt(sum / static_cast<double>(px.size()));
}

bool all_in_front(const Geometry& g, const std::vector<cv::Point3d>& world) {
  const cv::Matx33d r = rotation(g.rvec);
  for (const auto& w : world)
    if (!((r * cv::Vec3d(w) + g.tvec)[2] > 0)) return false;
  return true;
}

// A fit and how good it is.
struct Attempt {
  Geometry g;
  double rms = std::numeric_limits<double>::infinity();
  bool in_front = false;
  bool better_than(const Attempt& o) const {
    return (in_front && !o.in_front) || (in_front == o.in_front && rms < o.rms);
  }
};

// Levenberg–Marquardt with Marquardt's scaling (the damping λ·diag(JᵀJ)) on the
// reprojection error. Tried instead and dropped: cv::calibrateCamera from the same intrinsic
// seeds (CALIB_USE_INTRINSIC_GUESS) starts from a pose of its own and, in a few of the 100
// synthetic rooms of calibration_test.cpp, ends away from the minimum (orientation p95 0.60°
// against the maximum likelihood's 0.39°, fx p95 2.0 % against 1.3 %); this fit matches it.
Attempt refine_jointly(Geometry g, const std::vector<cv::Point3d>& world,
                       const std::vector<cv::Point2d>& px, int width, int radial) {
  const int count = FreeParameters{true, radial}.count();
  cv::Mat x(count, 1, CV_64F, cv::Scalar(0));
  const double scale = width;
  for (int i = 0; i < 3; ++i) {
    x.at<double>(i) = g.rvec[i];
    x.at<double>(3 + i) = g.tvec[i];
  }
  x.at<double>(6) = g.k(0, 0) / scale;
  x.at<double>(7) = g.k(0, 2) / scale;
  x.at<double>(8) = g.k(1, 2) / scale;
  const ReprojectionError f(world, px, radial, scale);
  cv::Mat r, j;
  f.compute(x, r, j);
  double cost = r.dot(r), lambda = 1e-3;
  for (int iteration = 0; iteration < 200 && lambda < 1e12; ++iteration) {
    const cv::Mat a = j.t() * j, grad = j.t() * r;
    cv::Mat damped = a.clone(), step;
    for (int i = 0; i < count; ++i)
      damped.at<double>(i, i) += lambda * std::max(a.at<double>(i, i), 1e-12);
    cv::solve(damped, grad, step, cv::DECOMP_CHOLESKY);
    const cv::Mat trial = x - step;
    cv::Mat r_trial;
    f.compute(trial, r_trial, cv::noArray());
    const double trial_cost = r_trial.dot(r_trial);
    if (std::isfinite(trial_cost) && trial_cost < cost) {
      const bool converged = cost - trial_cost < 1e-14 * cost;
      x = trial;
      cost = trial_cost;
      lambda = std::max(lambda / 10, 1e-12);
      if (converged) break;
      f.compute(x, r, j);
    } else {
      lambda *= 10;
    }
  }
  Attempt a;
  a.g = ReprojectionError::geometry(x, scale);
  a.rms = rms_of(a.g, world, px);
  a.in_front = a.g.k(0, 0) > 0 && std::isfinite(a.rms) && all_in_front(a.g, world);
  return a;
}

// Seeds for the joint fit: for intrinsic guesses (the DLT's where it is plausible — it needs
// ≥ 2 points off a dominant plane —, and a grid of focal lengths and principal points, lens
// shift up or down included) the pose by initial_pose; the few best by RMS are refined jointly and
// the best fit with every point in front wins.
Geometry solve_intrinsics_and_pose(const std::vector<cv::Point3d>& world,
                                   const std::vector<cv::Point2d>& px, int width, int height,
                                   int radial) {
  std::vector<cv::Matx33d> guesses;
  const cv::Matx33d dlt = dlt_intrinsics(world, px);
  if (std::isfinite(dlt(0, 0)) && dlt(0, 0) > 0.1 * width && dlt(0, 0) < 50.0 * width &&
      std::isfinite(dlt(0, 2) + dlt(1, 2)))
    guesses.push_back(dlt);
  for (double throw_ratio : {0.5, 0.8, 1.2, 1.8, 2.7, 4.0})
    for (double shift : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      const double f = throw_ratio * width;
      guesses.emplace_back(f, 0, 0.5 * (width - 1), 0, f, shift * (height - 1), 0, 0, 1);
    }
  std::vector<Attempt> seeds;
  for (const cv::Matx33d& k : guesses) {
    Attempt a;
    a.g.k = k;
    cv::Mat rvec, tvec;
    if (!initial_pose(world, px, k, a.g.dist, rvec, tvec)) continue;
    a.g.rvec = cv::Vec3d(rvec);
    a.g.tvec = cv::Vec3d(tvec);
    a.rms = rms_of(a.g, world, px);
    a.in_front = all_in_front(a.g, world);
    seeds.push_back(a);
  }
  CA_CHECK(!seeds.empty());
  std::sort(seeds.begin(), seeds.end(),
            [](const Attempt& a, const Attempt& b) { return a.better_than(b); });
  constexpr std::size_t kRefined = 4;
  Attempt best;
  for (std::size_t i = 0; i < std::min(kRefined, seeds.size()); ++i) {
    const Attempt a = refine_jointly(seeds[i].g, world, px, width, radial);
    if (a.better_than(best)) best = a;
  }
  return best.g;
}

// ---- the covariance ----

// The reprojection Jacobian of `world` with respect to the free parameters (2n × p).
cv::Mat free_jacobian(const std::vector<cv::Point3d>& world, const Geometry& g,
                      const FreeParameters& free) {
  std::vector<cv::Point2d> projected;
  cv::Mat full;
  cv::projectPoints(world, g.rvec, g.tvec, g.k, g.dist, projected, full);
  return ReprojectionError::free_jacobian_columns(full, g, free);
}

// The rotation vector of a rotation close to the identity, from its skew part (cv::Rodrigues
// returns 0 for angles below 1e-5).
cv::Vec3d small_rotation(const cv::Matx33d& m) {
  return 0.5 * cv::Vec3d(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

// σ of a linear function of the parameters: √trace(A Σ Aᵀ), A (k × p).
double propagated_sigma(const cv::Mat& a, const cv::Mat& covariance) {
  const cv::Mat c = a * covariance * a.t();
  return std::sqrt(std::max(0.0, cv::trace(c)[0]));
}

CalibrationUncertainty uncertainty_of(const Geometry& g, const cv::Mat& cov,
                                      const FreeParameters& free) {
  const int p = free.count();
  constexpr double h = 1e-7;
  cv::Mat a_pos = cv::Mat::zeros(3, p, CV_64F), a_rot = cv::Mat::zeros(3, p, CV_64F);
  const cv::Matx33d r0 = rotation(g.rvec);
  for (int i = 0; i < 6; ++i) {
    cv::Vec3d rp = g.rvec, rm = g.rvec, tp = g.tvec, tm = g.tvec;
    if (i < 3) {
      rp[i] += h;
      rm[i] -= h;
    } else {
      tp[i - 3] += h;
      tm[i - 3] -= h;
    }
    const cv::Vec3d dc = (centre_of(rp, tp) - centre_of(rm, tm)) / (2 * h);
    for (int k = 0; k < 3; ++k) a_pos.at<double>(k, i) = dc[k];
    if (i < 3) {  // the small rotation R(r + h e_i) R(r)ᵀ, as a rotation vector
      const cv::Vec3d w = small_rotation(rotation(rp) * r0.t()),
                      wm = small_rotation(rotation(rm) * r0.t());
      for (int k = 0; k < 3; ++k) a_rot.at<double>(k, i) = (w[k] - wm[k]) / (2 * h);
    }
  }
  CalibrationUncertainty u;
  u.position_m = propagated_sigma(a_pos, cov);
  u.orientation_deg = propagated_sigma(a_rot, cov) * 180 / kPi;
  if (free.intrinsics) u.fx_rel = std::sqrt(cov.at<double>(6, 6)) / g.k(0, 0);
  return u;
}

// ---- the result ----

ProjectorCalibration calibration_of(const Geometry& g, const CorrespondenceSet& set,
                                    const Vec3& origin) {
  ProjectorCalibration c;
  c.file = set.file;
  c.intrinsics = {set.width, set.height, g.k(0, 0), g.k(1, 1), g.k(0, 2), g.k(1, 2)};
  const double* d = g.dist.ptr<double>();
  c.distortion = {d[0], d[1], d[2], d[3], d[4]};
  const cv::Matx33d r = rotation(g.rvec);
  c.right = {r(0, 0), r(0, 1), r(0, 2)};
  c.down = {r(1, 0), r(1, 1), r(1, 2)};
  c.forward = {r(2, 0), r(2, 1), r(2, 2)};
  const cv::Vec3d centre = centre_of(g.rvec, g.tvec);
  c.position = origin + Vec3(centre[0], centre[1], centre[2]);
  return c;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

MisalignmentMap misalignment_map(const CalibrationSolution& s) {
  MisalignmentMap m;
  std::vector<double> depths;
  for (const PointResidual& r : s.residuals) depths.push_back(r.depth_m);
  m.depth_m = quantile(depths, 0.5);
  m.columns = 16;
  m.rows = 9;
  const PinholeIntrinsics& k = s.calibration.intrinsics;
  for (int row = 0; row < m.rows; ++row)
    for (int col = 0; col < m.columns; ++col) {
      const glm::dvec2 centre((col + 0.5) * k.width / m.columns - 0.5,
                              (row + 0.5) * k.height / m.rows - 0.5);
      m.centres.push_back(centre);
      m.sigma_px.push_back(s.expected_misalignment_px(centre, m.depth_m));
    }
  m.median_px = quantile(m.sigma_px, 0.5);
  m.p95_px = quantile(m.sigma_px, 0.95);
  m.max_px = *std::max_element(m.sigma_px.begin(), m.sigma_px.end());
  std::vector<std::size_t> order(m.sigma_px.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return m.sigma_px[a] > m.sigma_px[b]; });
  for (std::size_t i : order)
    if (m.sigma_px[i] > kMisalignmentLimitPx) m.more_points_near.push_back(m.centres[i]);
  return m;
}

}  // namespace

double CalibrationSolution::expected_misalignment_px(const glm::dvec2& pixel,
                                                     double depth_m) const {
  const std::optional<glm::dvec2> n = calibration.normalised(pixel);
  if (!n) return std::numeric_limits<double>::infinity();
  const Vec3 world =
      calibration.position +
      (calibration.right * n->x + calibration.down * n->y + calibration.forward) * depth_m;
  Geometry g;
  const PinholeIntrinsics& k = calibration.intrinsics;
  g.k = camera_matrix(k);
  g.dist = dist_coeffs(calibration.distortion);
  const cv::Matx33d r(calibration.right.x, calibration.right.y, calibration.right.z,
                      calibration.down.x, calibration.down.y, calibration.down.z,
                      calibration.forward.x, calibration.forward.y, calibration.forward.z);
  cv::Rodrigues(r, g.rvec);
  const Vec3 c = calibration.position - origin;
  g.tvec = -(r * cv::Vec3d(c.x, c.y, c.z));
  const Vec3 x = world - origin;
  FreeParameters free{intrinsics_solved, radial_terms};
  const cv::Mat j = free_jacobian({cv::Point3d(x.x, x.y, x.z)}, g, free);
  const int p = free.count();
  const cv::Mat cov(p, p, CV_64F, const_cast<double*>(covariance.data()));
  return propagated_sigma(j, cov);
}

CalibrationSolution solve_projector_calibration(const CorrespondenceSet& set) {
  CalibrationSolution s;
  const bool free_intrinsics = !set.intrinsics.has_value();
  check_geometry(set, free_intrinsics, &s.warnings);
  const int n = static_cast<int>(set.points.size());
  FreeParameters free;
  free.intrinsics = free_intrinsics;
  if (free_intrinsics) free.radial = n >= kPointsForK2 ? 2 : n >= kPointsForK1 ? 1 : 0;

  for (const Correspondence& p : set.points) s.origin += p.world / double(n);
  const std::vector<cv::Point3d> world = centred_world(set, s.origin);
  const std::vector<cv::Point2d> px = pixels(set);
  const Geometry g = free_intrinsics
                         ? solve_intrinsics_and_pose(world, px, set.width, set.height, free.radial)
                         : solve_pose(world, px, *set.intrinsics, set.distortion);

  s.calibration = calibration_of(g, set, s.origin);
  s.intrinsics_solved = free_intrinsics;
  s.radial_terms = free.radial;
  s.parameters = free.count();

  // Residuals, and no point behind the projector.
  double sum2 = 0;
  for (const Correspondence& p : set.points) {
    PointResidual r;
    r.depth_m = s.calibration.to_projector(p.world).z;
    if (!(r.depth_m > 0))
      throw InputError(p.loc, p.label() + " is behind the projector in the best fit (" +
                                  format_number(r.depth_m, 3) +
                                  " m along its axis): its model point or its pixel is wrong");
    r.predicted = *s.calibration.project(p.world);
    r.residual = p.pixel - r.predicted;
    sum2 += glm::dot(r.residual, r.residual);
    s.residuals.push_back(r);
  }
  s.rms_px = std::sqrt(sum2 / n);
  const int dof = 2 * n - s.parameters;
  s.sigma_px = std::sqrt(std::max(dof > 0 ? sum2 / dof : 0.0, kClickVariancePx2));
  for (std::size_t i = 0; i < set.points.size(); ++i) {
    const double e = glm::length(s.residuals[i].residual);
    if (e > 3 * s.rms_px)
      s.warnings.push_back(set.points[i].loc.str() + ": " + set.points[i].label() + " is " +
                           format_number(e, 3) + " px off the fit, more than 3 × the RMS (" +
                           format_number(s.rms_px, 3) +
                           " px): check its model point and click it again");
  }

  // The covariance at the solution.
  const cv::Mat j = free_jacobian(world, g, free);
  cv::Mat jtj_inv;
  cv::invert(j.t() * j, jtj_inv, cv::DECOMP_SVD);
  const cv::Mat cov = jtj_inv * (s.sigma_px * s.sigma_px);
  s.covariance.assign(cov.begin<double>(), cov.end<double>());
  s.uncertainty = uncertainty_of(g, cov, free);
  s.misalignment = misalignment_map(s);
  return s;
}

}  // namespace ca
