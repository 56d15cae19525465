// The scene: what scene.json and its OBJ/MTL model say, converted to the world frame.
//
// World frame: x east, y north, z up, metres (the model's `up`, `scale` and `north` are
// applied on load). Coordinates stay in double and are not re-centred, so a building at
// UTM-sized offsets keeps its millimetres.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/base/error.h"
#include "common/base/types.h"
#include "common/light/photometry.h"
#include "common/scene/grids.h"
#include "common/scene/room_outline.h"

namespace ca {

enum class MaterialKind { Diffuse, Glazing, Emitter };
const char* to_string(MaterialKind kind);

struct Material {
  std::string name;
  MaterialKind kind = MaterialKind::Diffuse;
  Rgb reflectance;                   // linear sRGB, each channel in [0, 1]
  bool editable = true;              // editable materials become variables of the equations
  double transmittance = 0;          // glazing only, in [0, 1]
  Rgb exitance;                      // emitter only, lm/m² per channel
  std::optional<double> patch_size;  // metres; overrides the global size on this material
  FileLoc defined_at;                // scene.json line, or the MTL file when only the MTL names it
};

struct Site {
  double latitude = 0;   // degrees, north positive
  double longitude = 0;  // degrees, east positive
  double timezone = 0;   // hours east of UTC
  double elevation = 0;  // metres above sea level
};

struct PointLight {
  std::string name;
  Vec3 position;        // world frame
  double flux_lm = 0;   // luminous flux (with photometry: of the luminaire, defaults to its file's)
  Rgb colour{1, 1, 1};  // relative spectral tint; luminance-normalised on use
  // Its intensity distribution from an IES or EULUMDAT file; null: isotropic.
  std::shared_ptr<const LuminaireDistribution> distribution;
  // 4π I(d) / Φ towards unit world direction d: 1 for an isotropic light.
  double relative_intensity(const Vec3& d) const {
    return distribution ? distribution->relative(d) : 1.0;
  }
};

struct Sensor {
  std::string name;
  Vec3 position;  // world frame
  Vec3 normal;    // world frame, unit length
};

// Triangles after loading: polygons of the OBJ fan-triangulated, degenerate ones removed.
struct Mesh {
  struct Triangle {
    std::array<std::uint32_t, 3> v{};  // indices into positions
    MaterialId material;
    FaceId face;       // the OBJ polygon this came from (several triangles share a quad's face)
    int obj_line = 0;  // line of the face in the OBJ, for messages
  };
  std::vector<Vec3> positions;  // world frame
  std::vector<Triangle> triangles;
};

// Triangles rejected on load, counted by reason (docs/extremes.md: rejected with a message).
struct DroppedTriangles {
  int zero_area = 0;  // area below 1e-12 of the model's bounding-box diagonal squared
  int sliver = 0;     // smallest angle below the sliver threshold
  std::vector<std::string> messages;  // one per dropped triangle, with its OBJ line
  int total() const { return zero_area + sliver; }
};

struct PatchSettings {
  double size = 0.25;  // metres, longest allowed patch edge
};

struct Scene {
  std::filesystem::path scene_file;     // as given
  std::filesystem::path geometry_file;  // resolved against the scene file's folder
  std::string up = "y";
  double scale = 1.0;
  Vec3 north_model{0, 0, -1};  // as written, in model coordinates
  Site site;
  double ground_reflectance = 0.2;
  PatchSettings patches;
  std::vector<Material> materials;  // every material the model uses, MaterialId = index
  std::vector<PointLight> lights;
  std::vector<Sensor> sensors;  // as listed, then the points of each grid
  std::vector<Grid> grids;      // their points are sensors [first_sensor, + point_count())
  // Rooms, world frame (plan x east, y north; heights z): from scene.json "rooms", else from
  // the spaces of an IFC geometry. Empty: the viewer finds rooms in the geometry itself.
  std::vector<RoomOutline> rooms;
  Mesh mesh;
  DroppedTriangles dropped;
  // Things the user may want to know but that don't stop loading, each "file:line: what":
  // materials in scene.json the model doesn't use, emitters taken from an MTL Ke, ignored OBJ
  // statements, dropped triangles (one summary line; the details are in `dropped`).
  std::vector<std::string> warnings;

  std::optional<MaterialId> find_material(const std::string& name) const;
  // The patch size a material's surfaces are cut to.
  double patch_size(MaterialId m) const;
};

// Below this smallest angle a triangle is a sliver. Small on purpose: thin triangles such as a
// 5 mm trim along a 10 m wall (0.03 degrees) are real surfaces that the patcher re-cuts; only
// triangles whose shape is lost in the coordinates' rounding are dropped.
inline constexpr double kDefaultSliverAngleDegrees = 1e-3;

struct SceneLoadOptions {
  bool strict = false;  // fail on degenerate triangles instead of dropping them with a warning
  double sliver_angle_degrees = kDefaultSliverAngleDegrees;
};

// The model -> world transform of a loaded scene (up axis, north and scale), for positions and
// directions written in model coordinates (as in the OBJ, and lights and sensors in scene.json).
Vec3 model_to_world_point(const Scene& scene, const Vec3& model_point);
Vec3 model_to_world_direction(const Scene& scene, const Vec3& model_direction);  // unit length

// Reads scene.json and its model (docs/scene-format.md): an OBJ, or an IFC file imported in
// memory (docs/ifc-import.md), its import notes among the warnings. Throws InputError naming the
// file, the line and what is wrong; warnings are in Scene::warnings, dropped triangles in
// Scene::dropped.
Scene load_scene(const std::filesystem::path& scene_file, const SceneLoadOptions& options = {});

}  // namespace ca
