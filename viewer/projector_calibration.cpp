#include "viewer/projector_calibration.h"

#include <cmath>

#include "common/file/json_reader.h"

namespace ca {

// ---- lens and pinhole ----

glm::dvec2 LensDistortion::apply(const glm::dvec2& n) const {
  const double x = n.x, y = n.y, r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

glm::dmat2 LensDistortion::jacobian(const glm::dvec2& n) const {
  const double x = n.x, y = n.y, r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double d_radial_d_r2 = k1 + r2 * (2 * k2 + 3 * k3 * r2);
  const double rx = 2 * x * d_radial_d_r2, ry = 2 * y * d_radial_d_r2;  // ∂radial/∂x, ∂y
  glm::dmat2 j;  // column-major: j[column][row]
  j[0][0] = radial + x * rx + 2 * p1 * y + 6 * p2 * x;
  j[1][0] = x * ry + 2 * p1 * x + 2 * p2 * y;
  j[0][1] = y * rx + 2 * p1 * x + 2 * p2 * y;
  j[1][1] = radial + y * ry + 6 * p1 * y + 2 * p2 * x;
  return j;
}

std::optional<glm::dvec2> LensDistortion::remove(const glm::dvec2& distorted) const {
  if (none()) return distorted;
  glm::dvec2 p = distorted;
  const double tolerance = 1e-13 * (1 + glm::length(distorted));
  for (int iteration = 0; iteration < 50; ++iteration) {
    const glm::dvec2 error = apply(p) - distorted;
    const glm::dmat2 j = jacobian(p);
    const double det = glm::determinant(j);
    // A non-positive determinant: the model folds over here, beyond its calibrated range.
    if (!(det > 1e-9) || !(glm::length(p) < 1e3)) return std::nullopt;
    if (glm::length(error) <= tolerance) return p;
    p -= glm::inverse(j) * error;
  }
  return std::nullopt;
}

glm::dmat4 PinholeIntrinsics::gl_projection(double near_plane, double far_plane) const {
  const double w = width, h = height, n = near_plane, f = far_plane;
  glm::dmat4 m(0.0);  // column-major: m[column][row]
  m[0][0] = 2 * fx / w;
  m[2][0] = 1 - 2 * (cx + 0.5) / w;
  m[1][1] = 2 * fy / h;
  m[2][1] = 2 * (cy + 0.5) / h - 1;
  m[2][2] = -(f + n) / (f - n);
  m[3][2] = -2 * f * n / (f - n);
  m[2][3] = -1;
  return m;
}

// ---- the projector ----

Vec3 ProjectorCalibration::to_projector(const Vec3& world) const {
  const Vec3 d = world - position;
  return {glm::dot(right, d), glm::dot(down, d), glm::dot(forward, d)};
}

std::optional<glm::dvec2> ProjectorCalibration::project(const Vec3& world) const {
  const Vec3 p = to_projector(world);
  if (!(p.z > 0)) return std::nullopt;
  const glm::dvec2 d = distortion.apply({p.x / p.z, p.y / p.z});
  const PinholeIntrinsics& k = intrinsics;
  return glm::dvec2(k.fx * d.x + k.cx, k.fy * d.y + k.cy);
}

std::optional<glm::dvec2> ProjectorCalibration::normalised(const glm::dvec2& pixel) const {
  const PinholeIntrinsics& k = intrinsics;
  return distortion.remove({(pixel.x - k.cx) / k.fx, (pixel.y - k.cy) / k.fy});
}

Vec3 ProjectorCalibration::direction(const glm::dvec2& n) const {
  return glm::normalize(right * n.x + down * n.y + forward);
}

double ProjectorCalibration::pixel_solid_angle(const glm::dvec2& n) const {
  const double area =
      1 / (intrinsics.fx * intrinsics.fy * glm::determinant(distortion.jacobian(n)));
  return area / std::pow(1 + n.x * n.x + n.y * n.y, 1.5);
}

Camera ProjectorCalibration::camera(const PinholeIntrinsics& pinhole) const {
  Camera c;
  c.eye = position;
  c.target = position + forward;
  c.up = -down;
  c.near_plane = near_plane;
  c.far_plane = far_plane;
  c.projection = pinhole.gl_projection(near_plane, far_plane);
  return c;
}

// ---- the file ----

namespace {

Vec3 to_vec3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

int read_size(const JsonNode& node) {
  const double v = node.number();
  if (v != std::floor(v) || v < 16 || v > 16384)
    node.fail(node.label() + " must be a whole number of pixels in 16..16384, got " +
              format_number(v));
  return static_cast<int>(v);
}

}  // namespace

void read_projector_resolution(const JsonNode& root, ProjectorCalibration* c) {
  const JsonNode node = root.required("resolution");
  const std::vector<JsonNode> wh = node.elements();
  if (wh.size() != 2)
    node.fail(node.label() + " must be [width, height], got " + std::to_string(wh.size()) +
              " numbers");
  c->intrinsics.width = read_size(wh[0]);
  c->intrinsics.height = read_size(wh[1]);
}

void read_projector_intrinsics(const JsonNode& root, ProjectorCalibration* c) {
  const JsonNode node = root.required("intrinsics");
  node.expect_fields({"fx", "fy", "cx", "cy"}, quote("intrinsics"));
  c->intrinsics.fx = node.required("fx").positive();
  c->intrinsics.fy = node.required("fy").positive();
  c->intrinsics.cx = node.required("cx").number();
  c->intrinsics.cy = node.required("cy").number();
}

void read_projector_distortion(const JsonNode& root, ProjectorCalibration* c) {
  const std::optional<JsonNode> node = root.find("distortion");
  if (!node) return;
  LensDistortion& d = c->distortion;
  double* const fields[5] = {&d.k1, &d.k2, &d.p1, &d.p2, &d.k3};
  if (node->json().is_array()) {  // OpenCV's distCoeffs order
    const std::vector<JsonNode> v = node->elements();
    if (v.size() != 5)
      node->fail(node->label() + " must be [k1, k2, p1, p2, k3] (OpenCV's order), got " +
                 std::to_string(v.size()) + " numbers");
    for (std::size_t i = 0; i < 5; ++i) *fields[i] = v[i].number();
    return;
  }
  node->expect_fields({"k1", "k2", "p1", "p2", "k3"}, quote("distortion"));
  const char* names[5] = {"k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 5; ++i)
    if (auto n = node->find(names[i])) *fields[i] = n->number();
}

namespace {

// Rows of a world → projector rotation, checked and made exactly orthonormal.
void read_rotation(const JsonNode& node, ProjectorCalibration* c) {
  const std::vector<JsonNode> rows = node.elements();
  if (rows.size() != 3)
    node.fail(node.label() + " must be 3 rows of 3 numbers (world → projector, OpenCV's R)");
  const Vec3 r0 = to_vec3(rows[0].triple()), r1 = to_vec3(rows[1].triple()),
             r2 = to_vec3(rows[2].triple());
  constexpr double kTolerance = 1e-4;  // rounded printouts of a rotation still pass
  const double worst = std::max({std::abs(glm::length(r0) - 1), std::abs(glm::length(r1) - 1),
                                 std::abs(glm::length(r2) - 1), std::abs(glm::dot(r0, r1)),
                                 std::abs(glm::dot(r0, r2)), std::abs(glm::dot(r1, r2))});
  if (worst > kTolerance)
    node.fail(node.label() +
              " is not a rotation: its rows must be unit length and at right angles (off by " +
              format_number(worst, 3) + ")");
  if (glm::dot(glm::cross(r0, r1), r2) < 0)
    node.fail(node.label() + " is a reflection (determinant −1), not a rotation");
  c->forward = glm::normalize(r2);
  c->right = glm::normalize(r0 - glm::dot(r0, c->forward) * c->forward);
  c->down = glm::cross(c->forward, c->right);
}

void read_pose(const JsonNode& root, ProjectorCalibration* c) {
  const JsonNode node = root.required("pose");
  node.expect_fields({"position", "translation", "target", "up", "rotation"}, quote("pose"));
  const auto target = node.find("target"), rotation = node.find("rotation");
  if (target.has_value() == rotation.has_value())
    node.fail("\"pose\" needs either \"target\" (with an optional \"up\") or \"rotation\", not " +
              std::string(target ? "both" : "neither"));
  const auto position = node.find("position"), translation = node.find("translation");
  if (translation && !rotation)
    translation->fail(translation->label() +
                      " goes with \"rotation\"; give \"position\" with \"target\"");
  if (position.has_value() == translation.has_value())
    node.fail("\"pose\" needs either \"position\" or \"translation\", not " +
              std::string(position ? "both" : "neither"));
  if (rotation) {
    if (auto up = node.find("up"))
      up->fail(up->label() + " goes with \"target\", not with \"rotation\"");
    read_rotation(*rotation, c);
    if (position) {
      c->position = to_vec3(position->triple());
    } else {  // OpenCV: X_p = R·X_w + t, so the centre is −Rᵀ·t
      const Vec3 t = to_vec3(translation->triple());
      c->position = -(c->right * t.x + c->down * t.y + c->forward * t.z);
    }
    return;
  }
  c->position = to_vec3(position->triple());
  const Vec3 to_target = to_vec3(target->triple()) - c->position;
  if (!(glm::length(to_target) > 1e-9))
    target->fail(target->label() + " is the projector's position");
  c->forward = glm::normalize(to_target);
  Vec3 up(0, 0, 1);
  std::optional<JsonNode> up_node = node.find("up");
  if (up_node) up = to_vec3(up_node->triple());
  const Vec3 side = glm::cross(c->forward, up);
  if (!(glm::length(side) > 1e-9 * std::max(1.0, glm::length(up))))
    (up_node ? *up_node : *target)
        .fail("\"pose\": \"up\" " + std::string(up_node ? "" : "(default [0, 0, 1]) ") +
              "is parallel to the viewing direction; give an \"up\" across it");
  c->right = glm::normalize(side);
  c->down = glm::cross(c->forward, c->right);
}

void read_clip(const JsonNode& root, ProjectorCalibration* c) {
  if (auto n = root.find("near")) c->near_plane = n->positive();
  if (auto n = root.find("far")) c->far_plane = n->positive();
  if (!(c->far_plane > c->near_plane)) {
    const JsonNode at = root.find("far") ? *root.find("far") : *root.find("near");
    at.fail("\"far\" (" + format_number(c->far_plane) + ") must be beyond \"near\" (" +
            format_number(c->near_plane) + ")");
  }
}

ProjectorResponse read_table(const JsonNode& node) {
  const std::vector<JsonNode> rows = node.elements();
  if (rows.size() < 2) node.fail(node.label() + " needs at least two rows [input, light]");
  std::vector<double> input;
  std::array<std::vector<double>, 3> light;
  std::size_t arity = 0;
  for (const JsonNode& row : rows) {
    const std::vector<JsonNode> v = row.elements();
    if (arity == 0) arity = v.size();
    if ((v.size() != 2 && v.size() != 4) || v.size() != arity)
      row.fail(row.label() +
               " must be [input, light] or [input, red, green, blue] like the first row");
    const double i = v[0].number_in(0, 1);
    if (input.empty() && i != 0) v[0].fail(v[0].label() + ": the table must start at input 0");
    if (!input.empty() && !(i > input.back())) v[0].fail(v[0].label() + ": inputs must increase");
    input.push_back(i);
    for (int ch = 0; ch < 3; ++ch) {
      const JsonNode& l = v[arity == 2 ? 1 : 1 + ch];
      const double value = l.number();
      if (value < 0) l.fail(l.label() + " must be 0 or more, got " + format_number(value));
      if (!light[ch].empty() && value < light[ch].back())
        l.fail(l.label() + ": the light must not fall as the input rises");
      light[ch].push_back(value);
    }
  }
  if (input.back() != 1) rows.back().fail(rows.back().label() + ": the table must end at input 1");
  for (auto& l : light) {
    const double top = l.back();
    if (!(top > l.front())) node.fail(node.label() + ": the light must rise between input 0 and 1");
    for (double& v : l) v /= top;
    l.back() = 1;
  }
  return ProjectorResponse::table(std::move(input), std::move(light));
}

}  // namespace

void read_projector_output(const JsonNode& root, ProjectorCalibration* c) {
  const JsonNode node = root.required("output");
  node.expect_fields({"flux_lm", "white", "gamma", "black_level", "response_table"},
                     quote("output"));
  ProjectorOutput& out = c->output;
  out.flux_lm = node.required("flux_lm").positive();
  if (auto n = node.find("white")) {
    const std::array<double, 3> t = n->triple();
    const Rgb w(t[0], t[1], t[2]);
    if (w.r < 0 || w.g < 0 || w.b < 0 || !(w.luminance() > 0))
      n->fail(n->label() + " must be a linear colour with no negative channel and some luminance");
    out.white = w / w.luminance();
  }
  const auto table = node.find("response_table");
  if (table) {
    for (const char* field : {"gamma", "black_level"})
      if (auto n = node.find(field))
        n->fail(quote(field) +
                " goes with the gamma curve; \"response_table\" already gives the response");
    out.response = read_table(*table);
    return;
  }
  double gamma = 2.2, black = 0;
  if (auto n = node.find("gamma")) gamma = n->positive();
  if (auto n = node.find("black_level")) {
    black = n->number_in(0, 1);
    if (black >= 1) n->fail(n->label() + " must be below 1 (the light of full white)");
  }
  out.response = ProjectorResponse::gamma(gamma, black);
}

ProjectorCalibration parse_projector_calibration(const JsonDocument& doc) {
  const JsonNode root = doc.root();
  if (!root.json().is_object())
    root.fail("a projector calibration must be a JSON object {...}, got " +
              json_type_phrase(root.json()));
  root.expect_fields({"resolution", "intrinsics", "distortion", "pose", "near", "far", "output",
                      "reprojection_rms_px", "residuals", "uncertainty", "misalignment_px",
                      "warnings", "solved_from"},
                     "the projector calibration");
  ProjectorCalibration c;
  c.file = doc.file();
  read_projector_resolution(root, &c);
  read_projector_intrinsics(root, &c);
  read_projector_distortion(root, &c);
  read_pose(root, &c);
  read_clip(root, &c);
  read_projector_output(root, &c);
  return c;
}

ProjectorCalibration load_projector_calibration(const std::filesystem::path& file) {
  const JsonDocument doc(file);
  return parse_projector_calibration(doc);
}

}  // namespace ca
