#include "viewer/calibration_points.h"

#include <cmath>

namespace ca {

std::string Correspondence::label() const {
  return "point " + std::to_string(index) + (name.empty() ? "" : " (" + name + ")");
}

namespace {

Correspondence read_point(const JsonNode& node, int index) {
  Correspondence p;
  p.index = index;
  p.loc = node.loc();
  const JsonNode owned = node.owned_by("point " + std::to_string(index));
  if (!owned.json().is_object())
    owned.fail(owned.label() +
               " must be an object {\"world\": [x, y, z], \"pixel\": [u, v]}, got " +
               json_type_phrase(owned.json()));
  owned.expect_fields({"world", "pixel", "name"}, owned.label());
  if (auto n = owned.find("name")) p.name = n->string();
  const std::array<double, 3> w = owned.required("world").triple();
  p.world = {w[0], w[1], w[2]};
  const JsonNode pixel = owned.required("pixel");
  const std::vector<JsonNode> uv = pixel.elements();
  if (uv.size() != 2)
    pixel.fail(pixel.label() + " must be [u, v], got " + std::to_string(uv.size()) + " numbers");
  p.pixel = {uv[0].number(), uv[1].number()};
  return p;
}

void check_pixel(const Correspondence& p, int width, int height) {
  // The image covers pixel centres 0..W−1 and their half-pixel borders.
  const bool inside = p.pixel.x >= -0.5 && p.pixel.x <= width - 0.5 && p.pixel.y >= -0.5 &&
                      p.pixel.y <= height - 0.5;
  if (!inside)
    throw InputError(p.loc, p.label() + ": pixel (" + format_number(p.pixel.x) + ", " +
                                format_number(p.pixel.y) + ") is outside the " +
                                std::to_string(width) + " × " + std::to_string(height) +
                                " image (pixel centres 0..W−1, 0..H−1)");
}

void check_duplicates(const std::vector<Correspondence>& points) {
  constexpr double kSamePoint = 1e-3;  // m: the same model point, clicked twice
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (glm::length(points[i].world - points[j].world) < kSamePoint)
        throw InputError(points[i].loc, points[i].label() + " is the same model point as " +
                                            points[j].label() + " (line " +
                                            std::to_string(points[j].loc.line) +
                                            "); give each model point once");
}

}  // namespace

CorrespondenceSet parse_correspondences(const JsonDocument& doc) {
  const JsonNode root = doc.root();
  if (!root.json().is_object())
    root.fail(
        "a correspondence file must be a JSON object {\"resolution\": ..., \"points\": ...}, "
        "got " +
        json_type_phrase(root.json()));
  root.expect_fields({"resolution", "intrinsics", "distortion", "points", "output"},
                     "the correspondence file");
  CorrespondenceSet set;
  set.file = doc.file();
  set.loc = FileLoc{doc.file(), 0};
  ProjectorCalibration c;
  read_projector_resolution(root, &c);
  set.width = c.intrinsics.width;
  set.height = c.intrinsics.height;
  if (root.find("intrinsics")) {
    read_projector_intrinsics(root, &c);
    read_projector_distortion(root, &c);
    set.intrinsics = c.intrinsics;
    set.distortion = c.distortion;
  } else if (auto d = root.find("distortion")) {
    d->fail(d->label() +
            " goes with \"intrinsics\" (the lens held fixed); without them the lens is "
            "solved");
  }
  if (auto out = root.find("output")) {
    read_projector_output(root, &c);
    set.output = out->json();
  }
  const JsonNode points = root.required("points");
  int index = 0;
  for (const JsonNode& node : points.elements()) set.points.push_back(read_point(node, ++index));
  for (const Correspondence& p : set.points) check_pixel(p, set.width, set.height);
  check_duplicates(set.points);
  return set;
}

CorrespondenceSet load_correspondences(const std::filesystem::path& file) {
  const JsonDocument doc(file);
  return parse_correspondences(doc);
}

}  // namespace ca
