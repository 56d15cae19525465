// Rooms as a scene names them (docs/scene-format.md, "rooms"): a floor outline in plan, the
// floor's height and the room's height. They come from an IFC file's spaces or from
// scene.json, and give the viewer its rooms and "grids": "rooms" its work planes.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "common/base/error.h"
#include "common/base/types.h"

namespace ca {

struct RoomOutline {
  std::string name;
  std::string storey;           // empty when not known
  std::vector<Vec2> footprint;  // plan polygon, counter-clockwise, last != first
  double floor_height = 0;      // m, of the floor on the up axis
  double height = 0;            // m, floor to ceiling
  FileLoc defined_at;
};

// The signed area of a plan polygon (positive counter-clockwise).
double signed_area(const std::vector<Vec2>& polygon);

// Whether a plan point lies inside the polygon (even-odd rule).
bool contains(const std::vector<Vec2>& polygon, Vec2 p);

// The polygon without repeated and collinear vertices (within `tolerance` m), counter-clockwise.
std::vector<Vec2> simplified_outline(std::vector<Vec2> polygon, double tolerance = 1e-6);

// The smallest rectangle around the polygon with one side along one of its edges: corner and
// the two edge vectors (u along the edge, v to its left).
struct PlanRectangle {
  Vec2 origin, u, v;
  double area() const { return std::abs(u.x * v.y - u.y * v.x); }
};
PlanRectangle bounding_rectangle(const std::vector<Vec2>& polygon);

// Rooms in a model file: the precompute report's "rooms" (docs/file-format.md), a JSON array of
// {"name", "storey", "footprint": [[x, y], ...], "floor_z", "height"} in the world frame.
std::string rooms_json(const std::vector<RoomOutline>& rooms);
// The rooms of a report; empty when it has none (files of scenes without rooms). Throws
// InputError when "rooms" is there but malformed.
std::vector<RoomOutline> rooms_from_report(std::string_view report_json);

}  // namespace ca
