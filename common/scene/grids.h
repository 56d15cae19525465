// Calculation grids (docs/scene-format.md, "grids"): a rectangular work plane cut into equal
// cells inside a border, one sensor at each cell centre, named "GRID[i,j]".
//
// The sensors are ordinary sensors of the scene (precomputed and evaluated like any other);
// the grid a sensor belongs to is in its name, so a model file needs nothing more to hold
// them, and the evaluation side finds the grids again from the names alone.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/error.h"
#include "common/base/types.h"

namespace ca {

struct Sensor;
struct RoomOutline;

// EN 12464-1 leaves a band along the walls out of the task area; 0.5 m is its suggestion.
inline constexpr double kDefaultGridBorder = 0.5;

// The plane of a grid as scene.json gives it, in the world frame: a rectangle with corner
// `origin` and edges `u` and `v` (perpendicular), and the sensors' normal.
struct GridPlane {
  Vec3 origin;
  Vec3 u, v;
  Vec3 normal;  // unit
};

struct Grid {
  std::string name;
  FileLoc defined_at;
  // The task area: the plane less its border. Corner, edges (full length) and normal.
  Vec3 origin, u, v, normal;
  int columns = 0;               // cells along u (index i)
  int rows = 0;                  // cells along v (index j)
  std::size_t first_sensor = 0;  // sensor of cell (i, j): first_sensor + j * columns + i

  std::size_t point_count() const { return static_cast<std::size_t>(columns) * rows; }
  Vec3 cell_centre(int i, int j) const;
};

// A grid as scene.json gives it; the places are for messages.
struct GridSpec {
  std::string name;
  FileLoc at;  // the grid in scene.json
  GridPlane plane;
  double spacing = 0;  // m, the longest cell edge allowed
  double border = kDefaultGridBorder;
  FileLoc spacing_at, border_at;
};

// Cuts the plane less the border on every side into the fewest equal cells no longer than the
// spacing in either direction (so the spacing used is at most the one asked for) and appends
// the sensors at the cell centres to `sensors`. Throws InputError when the spacing is not
// positive, the border is negative or leaves nothing of the plane.
Grid expand_grid(const GridSpec& spec, std::vector<Sensor>* sensors);

// A grid per room ("grids": "rooms"): a work plane `height` above each room's floor, over the
// room's footprint (its smallest enclosing rectangle along one of its walls).
inline constexpr double kDefaultRoomGridHeight = 0.8;   // m, EN 12464-1's usual work plane
inline constexpr double kDefaultRoomGridSpacing = 0.5;  // m
struct RoomGridSpec {
  FileLoc at;  // the "grids" entry
  double height = kDefaultRoomGridHeight;
  double spacing = kDefaultRoomGridSpacing;
  double border = kDefaultGridBorder;
  FileLoc spacing_at, border_at;
};

// The grid of one room, named after it, its points appended to `sensors`; nullopt (with a
// warning) when the border leaves nothing of the room. A footprint that is not a rectangle
// gets a warning: its grid covers the enclosing rectangle, points outside the room included.
std::optional<Grid> expand_room_grid(const RoomGridSpec& spec, const RoomOutline& room,
                                     std::vector<Sensor>* sensors,
                                     std::vector<std::string>* warnings);

// "desk[3,0]": the name of grid point (i, j).
std::string grid_point_name(std::string_view grid, int i, int j);

struct GridPointName {
  std::string grid;
  int i = 0, j = 0;
};
// The grid and cell a sensor name stands for, if it has the form "NAME[i,j]".
std::optional<GridPointName> parse_grid_point_name(std::string_view name);

}  // namespace ca
