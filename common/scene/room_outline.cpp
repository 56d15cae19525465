#include "common/scene/room_outline.h"

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>

namespace ca {

namespace {
double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
}  // namespace

double signed_area(const std::vector<Vec2>& polygon) {
  double twice = 0;
  for (std::size_t i = 0, n = polygon.size(); i < n; ++i)
    twice += cross(polygon[i], polygon[(i + 1) % n]);
  return 0.5 * twice;
}

bool contains(const std::vector<Vec2>& polygon, Vec2 p) {
  bool inside = false;
  for (std::size_t i = 0, n = polygon.size(), j = n - 1; i < n; j = i++) {
    const Vec2 a = polygon[i], b = polygon[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y))
      inside = !inside;
  }
  return inside;
}

std::vector<Vec2> simplified_outline(std::vector<Vec2> polygon, double tolerance) {
  bool changed = true;
  while (changed && polygon.size() >= 3) {
    changed = false;
    for (std::size_t i = 0; i < polygon.size() && polygon.size() >= 3; ++i) {
      const std::size_t n = polygon.size();
      const Vec2 prev = polygon[(i + n - 1) % n], here = polygon[i], next = polygon[(i + 1) % n];
      const double span = glm::length(next - prev);
      const bool repeated = glm::length(here - prev) <= tolerance;
      const bool collinear = span > 0 &&
                             std::abs(cross(next - prev, here - prev)) / span <= tolerance &&
                             glm::dot(here - prev, next - here) >= 0;
      if (repeated || collinear) {
        polygon.erase(polygon.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        --i;
      }
    }
  }
  if (signed_area(polygon) < 0) std::reverse(polygon.begin(), polygon.end());
  return polygon;
}

PlanRectangle bounding_rectangle(const std::vector<Vec2>& polygon) {
  PlanRectangle best{};
  double best_area = std::numeric_limits<double>::max();
  for (std::size_t e = 0, n = polygon.size(); e < n; ++e) {
    const Vec2 d = polygon[(e + 1) % n] - polygon[e];
    if (!(glm::length(d) > 0)) continue;
    const Vec2 ex = d / glm::length(d), ey(-ex.y, ex.x);
    double lo_x = std::numeric_limits<double>::max(), hi_x = -lo_x, lo_y = lo_x, hi_y = -lo_x;
    for (const Vec2& p : polygon) {
      lo_x = std::min(lo_x, glm::dot(p, ex)), hi_x = std::max(hi_x, glm::dot(p, ex));
      lo_y = std::min(lo_y, glm::dot(p, ey)), hi_y = std::max(hi_y, glm::dot(p, ey));
    }
    const double area = (hi_x - lo_x) * (hi_y - lo_y);
    // The first edge wins ties (1e-9 relative), so the result is deterministic.
    if (area < best_area * (1 - 1e-9)) {
      best_area = area;
      best.origin = lo_x * ex + lo_y * ey;
      best.u = (hi_x - lo_x) * ex;
      best.v = (hi_y - lo_y) * ey;
    }
  }
  return best;
}

std::string rooms_json(const std::vector<RoomOutline>& rooms) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const RoomOutline& r : rooms) {
    nlohmann::ordered_json footprint = nlohmann::ordered_json::array();
    for (const Vec2& p : r.footprint) footprint.push_back({p.x, p.y});
    list.push_back({{"name", r.name},
                    {"storey", r.storey},
                    {"footprint", footprint},
                    {"floor_z", r.floor_height},
                    {"height", r.height}});
  }
  return list.dump();
}

std::vector<RoomOutline> rooms_from_report(std::string_view report_json) {
  std::vector<RoomOutline> rooms;
  const nlohmann::json report = nlohmann::json::parse(report_json, nullptr, false);
  if (!report.is_object() || !report.contains("rooms")) return rooms;
  try {
    for (const nlohmann::json& r : report.at("rooms")) {
      RoomOutline room;
      room.name = r.at("name").get<std::string>();
      room.storey = r.at("storey").get<std::string>();
      for (const nlohmann::json& p : r.at("footprint"))
        room.footprint.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
      room.floor_height = r.at("floor_z").get<double>();
      room.height = r.at("height").get<double>();
      if (room.footprint.size() < 3 || !(room.height > 0)) throw std::out_of_range("footprint");
      rooms.push_back(std::move(room));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("the model file's report: \"rooms\" is malformed: ") + e.what());
  } catch (const std::out_of_range&) {
    throw InputError("the model file's report: \"rooms\": a room without a footprint or height");
  }
  return rooms;
}

}  // namespace ca
