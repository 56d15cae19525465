#include "common/scene/triangulate.h"

#include <algorithm>
#include <cmath>

namespace ca {

namespace {

// Twice the area vector of the polygon, from vertex differences so that coordinates far from
// the origin keep their precision.
Vec3 newell_normal(std::span<const Vec3> positions, std::span<const std::uint32_t> polygon) {
  const Vec3 origin = positions[polygon[0]];
  Vec3 n(0.0);
  for (std::size_t i = 1; i + 1 < polygon.size(); ++i) {
    n += glm::cross(positions[polygon[i]] - origin, positions[polygon[i + 1]] - origin);
  }
  return n;
}

double turn(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 u = b - a, v = c - b;
  return u.x * v.y - u.y * v.x;
}

// The polygon in its own plane, counter-clockwise when seen against the normal.
std::vector<Vec2> project(std::span<const Vec3> positions, std::span<const std::uint32_t> polygon,
                          const Vec3& normal) {
  const Vec3 n = glm::normalize(normal);
  const Vec3 a = std::abs(n.x) < 0.5 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 u = glm::normalize(glm::cross(a, n));
  const Vec3 v = glm::cross(n, u);
  const Vec3 origin = positions[polygon[0]];
  std::vector<Vec2> q;
  q.reserve(polygon.size());
  for (std::uint32_t i : polygon) {
    const Vec3 d = positions[i] - origin;
    q.emplace_back(glm::dot(d, u), glm::dot(d, v));
  }
  return q;
}

// Inclusive of the boundary, so that an ear never has another polygon vertex on its edges.
bool in_triangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  return turn(a, b, p) >= 0 && turn(b, c, p) >= 0 && turn(c, a, p) >= 0;
}

class EarClipper {
 public:
  EarClipper(std::vector<Vec2> q, double min_turn) : q_(std::move(q)), min_turn_(min_turn) {
    const int n = static_cast<int>(q_.size());
    prev_.resize(q_.size());
    next_.resize(q_.size());
    for (int i = 0; i < n; ++i) {
      prev_[i] = (i + n - 1) % n;
      next_[i] = (i + 1) % n;
    }
    remaining_ = n;
  }

  // Corner triples (positions in the polygon); false if it got stuck and fanned the rest.
  bool run(std::vector<std::array<int, 3>>* corners) {
    int i = 0;
    while (remaining_ > 3) {
      bool clipped = false;
      for (int tries = 0; tries < remaining_ && !clipped; ++tries) {
        if (is_ear(i)) {
          corners->push_back({prev_[i], i, next_[i]});
          i = remove(i);
          clipped = true;
        } else {
          i = next_[i];
        }
      }
      if (!clipped) {
        fan_rest(i, corners);
        return false;
      }
    }
    corners->push_back({prev_[i], i, next_[i]});
    return true;
  }

 private:
  bool is_ear(int b) const {
    const int a = prev_[b], c = next_[b];
    if (turn(q_[a], q_[b], q_[c]) <= min_turn_) return false;
    for (int j = next_[c]; j != a; j = next_[j]) {
      const Vec2& p = q_[j];
      if (p == q_[a] || p == q_[b] || p == q_[c]) continue;  // a vertex repeated, e.g. a bridge
      if (in_triangle(p, q_[a], q_[b], q_[c])) return false;
    }
    return true;
  }

  int remove(int i) {
    next_[prev_[i]] = next_[i];
    prev_[next_[i]] = prev_[i];
    --remaining_;
    return next_[i];
  }

  void fan_rest(int start, std::vector<std::array<int, 3>>* corners) const {
    for (int j = next_[start]; next_[j] != start; j = next_[j])
      corners->push_back({start, j, next_[j]});
  }

  std::vector<Vec2> q_;
  double min_turn_;
  std::vector<int> prev_, next_;
  int remaining_ = 0;
};

void fan(std::span<const std::uint32_t> polygon, std::vector<TriangleIndices>* out) {
  for (std::size_t i = 1; i + 1 < polygon.size(); ++i) {
    out->push_back({polygon[0], polygon[i], polygon[i + 1]});
  }
}

}  // namespace

bool triangulate_polygon(std::span<const Vec3> positions, std::span<const std::uint32_t> polygon,
                         std::vector<TriangleIndices>* out) {
  if (polygon.size() == 3) {
    out->push_back({polygon[0], polygon[1], polygon[2]});
    return true;
  }
  const Vec3 normal = newell_normal(positions, polygon);
  const double normal_length = glm::length(normal);
  if (!(normal_length > 0)) {
    fan(polygon, out);  // no plane at all: every triangle has zero area and is reported later
    return true;
  }
  const std::vector<Vec2> q = project(positions, polygon, normal);
  double extent = 0;
  for (const Vec2& p : q) extent = std::max({extent, std::abs(p.x), std::abs(p.y)});
  const double min_turn = 1e-12 * extent * extent;

  bool convex = true;
  const std::size_t n = q.size();
  for (std::size_t i = 0; i < n && convex; ++i) {
    convex = turn(q[i], q[(i + 1) % n], q[(i + 2) % n]) > min_turn;
  }
  if (convex) {
    fan(polygon, out);
    return true;
  }
  std::vector<std::array<int, 3>> corners;
  const bool clean = EarClipper(q, min_turn).run(&corners);
  for (const auto& c : corners) out->push_back({polygon[c[0]], polygon[c[1]], polygon[c[2]]});
  return clean;
}

TriangleShape triangle_shape(const Vec3& a, const Vec3& b, const Vec3& c) {
  TriangleShape shape;
  shape.area = 0.5 * glm::length(glm::cross(b - a, c - a));
  std::array<double, 3> sides = {glm::length(b - a), glm::length(c - b), glm::length(a - c)};
  std::sort(sides.begin(), sides.end());
  const double longer_product = sides[1] * sides[2];
  if (longer_product > 0) {
    // The smallest angle is opposite the shortest side; its sine is 2 area / (the other two).
    shape.smallest_angle_rad = std::asin(std::min(1.0, 2 * shape.area / longer_product));
  }
  return shape;
}

}  // namespace ca
