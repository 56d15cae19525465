#include "viewer/calibration_session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/base/error.h"
#include "common/file/atomic_write.h"
#include "viewer/calibration_request.h"

namespace ca {

namespace {

constexpr const char* kSource = "clicked points";  // the set's name in messages
constexpr double kSameMetres = 1e-3;               // calibration_points.h: a point given twice

std::string fixed(double v, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

Json triple(const Vec3& v) { return {v.x, v.y, v.z}; }

}  // namespace

Vec3 snap_to_corner(const Model& model, std::uint32_t patch, const Vec3& hit, double snap_m) {
  if (!(snap_m > 0)) return hit;
  Vec3 best = hit;
  double best_d = snap_m;
  auto consider = [&](const Vec3& v) {
    const double d = glm::length(v - hit);
    if (d < best_d) {
      best_d = d;
      best = v;
    }
  };
  if (patch < model.patch_count())
    for (std::uint32_t v : model.patch_vertices[patch]) consider(model.vertices[v]);
  for (const Vec3& v : model.vertices) consider(v);  // a corner of a neighbouring patch
  return best;
}

CalibrationSession::CalibrationSession(int width, int height, Json output,
                                       std::optional<PinholeIntrinsics> intrinsics,
                                       LensDistortion distortion)
    : width_(width),
      height_(height),
      output_(std::move(output)),
      intrinsics_(intrinsics),
      distortion_(distortion),
      cross_hair_(0.5 * (width - 1), 0.5 * (height - 1)) {
  if (width < 16 || height < 16 || width > 16384 || height > 16384)
    throw InputError("projector resolution " + std::to_string(width) + "x" +
                     std::to_string(height) + " is outside 16x16 .. 16384x16384");
  if (intrinsics_) {
    intrinsics_->width = width;
    intrinsics_->height = height;
  }
}

void CalibrationSession::pick(const Vec3& world, std::string name) {
  picked_ = world;
  picked_name_ = std::move(name);
}

void CalibrationSession::set_cross_hair(const glm::dvec2& pixel) {
  cross_hair_ = glm::clamp(pixel, glm::dvec2(0), glm::dvec2(width_ - 1, height_ - 1));
}

void CalibrationSession::move_cross_hair(double dx, double dy) {
  set_cross_hair(cross_hair_ + glm::dvec2(dx, dy));
}

std::optional<glm::dvec2> CalibrationSession::predicted_pixel() const {
  if (!solution_ || !picked_) return std::nullopt;
  return solution_->calibration.project(*picked_);
}

void CalibrationSession::confirm() {
  if (!picked_) throw InputError("calibration: pick a model point in the view first");
  for (const Correspondence& p : points_)
    if (glm::length(p.world - *picked_) < kSameMetres)
      throw InputError("calibration: this model point is " + p.label() +
                       " already; pick another one (or remove that one)");
  Correspondence c;
  c.world = *picked_;
  c.pixel = cross_hair_;
  c.name = picked_name_;
  c.index = static_cast<int>(points_.size()) + 1;
  c.loc = FileLoc{kSource, 0};
  points_.push_back(c);
  picked_.reset();
  picked_name_.clear();
}

bool CalibrationSession::remove_last() {
  if (points_.empty()) return false;
  points_.pop_back();
  return true;
}

CorrespondenceSet CalibrationSession::correspondence_set() const {
  CorrespondenceSet set;
  set.file = kSource;
  set.loc = FileLoc{kSource, 0};
  set.width = width_;
  set.height = height_;
  set.intrinsics = intrinsics_;
  if (intrinsics_) set.distortion = distortion_;
  set.points = points_;
  set.output = output_;
  return set;
}

Json CalibrationSession::points_json() const {
  Json j;
  j["resolution"] = {width_, height_};
  if (intrinsics_) {
    j["intrinsics"] = {{"fx", intrinsics_->fx},
                       {"fy", intrinsics_->fy},
                       {"cx", intrinsics_->cx},
                       {"cy", intrinsics_->cy}};
    j["distortion"] = {distortion_.k1, distortion_.k2, distortion_.p1, distortion_.p2,
                       distortion_.k3};
  }
  j["output"] = output_;
  Json points = Json::array();
  for (const Correspondence& p : points_) {
    Json q = {{"world", triple(p.world)}, {"pixel", {p.pixel.x, p.pixel.y}}};
    if (!p.name.empty()) q["name"] = p.name;
    points.push_back(std::move(q));
  }
  j["points"] = std::move(points);
  return j;
}

const CalibrationSolution& CalibrationSession::solve() {
  if (int(points_.size()) < points_needed())
    throw InputError(
        "calibration: " + std::to_string(points_.size()) + " points; " +
        std::to_string(points_needed()) + " or more are needed" +
        (intrinsics_ ? " (intrinsics held)" : " (intrinsics free: 6 or more, not in one plane)"));
  solution_ = solve_projector_calibration(correspondence_set());
  return *solution_;
}

std::vector<std::string> CalibrationSession::summary() const {
  std::vector<std::string> lines;
  lines.push_back(std::to_string(points_.size()) + " points (" + std::to_string(points_needed()) +
                  " needed" + (intrinsics_ ? ", intrinsics held)" : ", intrinsics free)"));
  if (!solution_) return lines;
  const CalibrationSolution& s = *solution_;
  lines.push_back("reprojection RMS " + fixed(s.rms_px, 2) + " px");
  lines.push_back("uncertainty (1 sigma): position " + fixed(100 * s.uncertainty.position_m, 1) +
                  " cm, orientation " + fixed(s.uncertainty.orientation_deg, 2) + " deg" +
                  (s.intrinsics_solved ? ", fx " + fixed(100 * s.uncertainty.fx_rel, 2) + " %"
                                       : std::string()));
  const MisalignmentMap& m = s.misalignment;
  lines.push_back("expected misalignment: median " + fixed(m.median_px, 2) + " px, p95 " +
                  fixed(m.p95_px, 2) + " px, max " + fixed(m.max_px, 2) + " px");
  if (!m.more_points_near.empty()) {
    std::string near = "above " + fixed(kMisalignmentLimitPx, 0) + " px: click more points near";
    for (std::size_t i = 0; i < std::min<std::size_t>(4, m.more_points_near.size()); ++i)
      near += (i ? ", (" : " (") + fixed(m.more_points_near[i].x, 0) + ", " +
              fixed(m.more_points_near[i].y, 0) + ")";
    lines.push_back(near);
  }
  for (const std::string& w : s.warnings) lines.push_back("warning: " + w);
  return lines;
}

void CalibrationSession::save(const std::string& calibration_path,
                              const std::string& points_path) const {
  if (!solution_) throw InputError("calibration: solve before saving");
  if (calibration_path.empty()) throw InputError("calibration: give the file to write");
  const CorrespondenceSet set = correspondence_set();
  const Json cal = calibration_json(*solution_, set, output_);
  write_file_atomically(calibration_path, [&](std::ostream& os) { os << cal.dump(2) << "\n"; });
  if (!points_path.empty()) {
    const Json points = points_json();
    write_file_atomically(points_path, [&](std::ostream& os) { os << points.dump(2) << "\n"; });
  }
}

Image CalibrationSession::projector_image() const {
  Image image;
  image.width = width_;
  image.height = height_;
  image.rgba.assign(4 * std::size_t(width_) * height_, 0);
  for (std::size_t i = 3; i < image.rgba.size(); i += 4) image.rgba[i] = 255;
  auto put = [&](long x, long y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
    std::uint8_t* p = &image.rgba[4 * (std::size_t(y) * width_ + std::size_t(x))];
    p[0] = r;
    p[1] = g;
    p[2] = b;
  };
  auto square = [&](const glm::dvec2& at, int half, std::uint8_t r, std::uint8_t g,
                    std::uint8_t b) {
    const long cx = std::lround(at.x), cy = std::lround(at.y);
    for (long dy = -half; dy <= half; ++dy)
      for (long dx = -half; dx <= half; ++dx) put(cx + dx, cy + dy, r, g, b);
  };
  const int mark = std::max(1, width_ / 640);
  for (const Correspondence& p : points_) square(p.pixel, mark + 1, 40, 200, 60);
  if (solution_)
    for (const PointResidual& r : solution_->residuals) square(r.predicted, mark, 230, 40, 40);
  // The cross-hair: full lines through the pixel, the pixel itself and its neighbours left dark
  // so that the aim is visible on the wall.
  const long cx = std::lround(cross_hair_.x), cy = std::lround(cross_hair_.y);
  for (long x = 0; x < width_; ++x)
    if (std::abs(x - cx) > 2) put(x, cy, 255, 255, 255);
  for (long y = 0; y < height_; ++y)
    if (std::abs(y - cy) > 2) put(cx, y, 255, 255, 255);
  return image;
}

}  // namespace ca
