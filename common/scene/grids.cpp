#include "common/scene/grids.h"

#include <charconv>
#include <cmath>

#include "common/base/messages.h"
#include "common/scene/room_outline.h"
#include "common/scene/scene.h"

namespace ca {

Vec3 Grid::cell_centre(int i, int j) const {
  return origin + ((i + 0.5) / columns) * u + ((j + 0.5) / rows) * v;
}

namespace {

// Cells along an edge of length `extent`: the fewest of at most `spacing` each. The slack
// keeps 5 m at 0.5 m at 10 cells despite rounding.
int cells_along(double extent, double spacing) {
  return std::max(1, static_cast<int>(std::ceil(extent / spacing - 1e-9)));
}

}  // namespace

Grid expand_grid(const GridSpec& spec, std::vector<Sensor>* sensors) {
  const std::string what = "grid " + quote(spec.name) + ": ";
  const GridPlane& plane = spec.plane;
  const double spacing = spec.spacing, border = spec.border;
  if (!(spacing > 0) || !std::isfinite(spacing)) {
    throw InputError(spec.spacing_at, what + "\"spacing\" must be a positive length in m, got " +
                                          format_number(spacing));
  }
  if (!(border >= 0) || !std::isfinite(border)) {
    throw InputError(spec.border_at,
                     what + "\"border\" must be 0 or more m, got " + format_number(border));
  }
  const double length_u = glm::length(plane.u), length_v = glm::length(plane.v);
  if (!(length_u > 2 * border) || !(length_v > 2 * border)) {
    throw InputError(spec.border_at, what + "a border of " + format_number(border) +
                                         " m on each side leaves nothing of the " +
                                         format_number(length_u, 4) + " x " +
                                         format_number(length_v, 4) + " m plane");
  }
  const Vec3 eu = plane.u / length_u, ev = plane.v / length_v;
  Grid g;
  g.name = spec.name;
  g.defined_at = spec.at;
  g.origin = plane.origin + border * eu + border * ev;
  g.u = (length_u - 2 * border) * eu;
  g.v = (length_v - 2 * border) * ev;
  g.normal = plane.normal;
  g.columns = cells_along(length_u - 2 * border, spacing);
  g.rows = cells_along(length_v - 2 * border, spacing);
  g.first_sensor = sensors->size();
  for (int j = 0; j < g.rows; ++j)
    for (int i = 0; i < g.columns; ++i)
      sensors->push_back({grid_point_name(spec.name, i, j), g.cell_centre(i, j), g.normal});
  return g;
}

std::optional<Grid> expand_room_grid(const RoomGridSpec& spec, const RoomOutline& room,
                                     std::vector<Sensor>* sensors,
                                     std::vector<std::string>* warnings) {
  const PlanRectangle r = bounding_rectangle(room.footprint);
  const double z = room.floor_height + spec.height;
  const std::string what = "grid of room " + quote(room.name);
  if (!(spec.height > 0) || !(spec.height < room.height)) {
    throw InputError(spec.at, what + ": the work plane " + format_number(spec.height) +
                                  " m above the floor must lie inside the room (" +
                                  format_number(room.height, 4) + " m high)");
  }
  if (std::min(glm::length(r.u), glm::length(r.v)) <= 2 * spec.border) {
    warnings->push_back(room.defined_at.str() + ": room " + quote(room.name) + " (" +
                        format_number(glm::length(r.u), 4) + " x " +
                        format_number(glm::length(r.v), 4) + " m) is too small for a grid with a " +
                        format_number(spec.border) + " m border; it has none");
    return std::nullopt;
  }
  const double area = std::abs(signed_area(room.footprint));
  if (r.area() > 1.001 * area) {
    warnings->push_back(room.defined_at.str() + ": room " + quote(room.name) +
                        " is not a rectangle (" + format_number(area, 4) + " m² of " +
                        format_number(r.area(), 4) +
                        " m² around it); its grid covers the enclosing rectangle");
  }
  GridSpec g;
  g.name = room.name;
  g.at = room.defined_at;
  g.plane.origin = Vec3(r.origin, z);
  g.plane.u = Vec3(r.u, 0);
  g.plane.v = Vec3(r.v, 0);
  g.plane.normal = Vec3(0, 0, 1);
  g.spacing = spec.spacing;
  g.border = spec.border;
  g.spacing_at = spec.spacing_at.line ? spec.spacing_at : spec.at;
  g.border_at = spec.border_at.line ? spec.border_at : spec.at;
  return expand_grid(g, sensors);
}

std::string grid_point_name(std::string_view grid, int i, int j) {
  return std::string(grid) + "[" + std::to_string(i) + "," + std::to_string(j) + "]";
}

std::optional<GridPointName> parse_grid_point_name(std::string_view name) {
  if (name.size() < 6 || name.back() != ']') return std::nullopt;
  const std::size_t open = name.rfind('[');
  if (open == std::string_view::npos || open == 0) return std::nullopt;
  const std::string_view inside = name.substr(open + 1, name.size() - open - 2);
  const std::size_t comma = inside.find(',');
  if (comma == std::string_view::npos) return std::nullopt;
  GridPointName p;
  p.grid = std::string(name.substr(0, open));
  auto whole_number = [](std::string_view text, int* value) {
    if (text.empty() || text.front() == '-' || text.front() == '+') return false;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
    return ec == std::errc() && end == text.data() + text.size();
  };
  if (!whole_number(inside.substr(0, comma), &p.i) || !whole_number(inside.substr(comma + 1), &p.j))
    return std::nullopt;
  return p;
}

}  // namespace ca
