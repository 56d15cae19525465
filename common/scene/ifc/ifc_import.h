// IFC in (docs/ifc-import.md): an IFC4 model's building elements as polygons with one material
// per IFC material or surface style, its windows as glazing, its spaces as rooms, its site and
// north, in metres from the file's own length unit.
//
// The IFC library (IFC++, Debian's libifcplusplus) parses the STEP file and turns the
// geometry into meshes (openings cut from walls with its CSG); this importer checks the file
// first (common/scene/ifc/step_file.h), picks what becomes what, and says what it left out.
//
// Frame: the IFC's own world frame, z up, metres (the length unit applied), so a scene naming
// the result takes "up": "z" and the importer's north.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/base/types.h"
#include "common/scene/obj_reader.h"
#include "common/scene/room_outline.h"

namespace ca {

// The light transmittance of glazing whose file gives none (a double-glazed unit's is about
// 0.7-0.8; a conservative value, reported wherever it is used).
inline constexpr double kDefaultGlazingTransmittance = 0.7;
// The reflectance of elements without a colour (reported with their ids).
inline constexpr double kDefaultImportGrey = 0.5;

struct ImportedMaterial {
  std::string name;      // as in ObjModel::materials
  Rgb reflectance;       // linear; glazing: 0 (as scene.json's glazing default)
  bool glazing = false;  // IfcWindow panes and transparent styles
  double transmittance = 0;
  bool colour_defaulted = false;         // no IFC colour: grey kDefaultImportGrey
  bool transmittance_defaulted = false;  // no VisibleLightTransmittance: the default
  std::string source;                    // "IfcMaterial #17, colour from IfcSurfaceStyle #20"
  int elements = 0;                      // elements using it
};

// Something of the file the import leaves out or changes, for the report.
struct ImportNote {
  int entity_id = 0;
  std::string ifc_class;  // "IfcWall"
  std::string what;       // "no geometry the library could convert"
};

struct IfcImport {
  std::string file;
  std::string schema;
  std::string length_unit;  // "millimetre (IfcSIUnit #7)"
  double metres_per_unit = 1;
  std::optional<double> latitude, longitude, elevation;  // IfcSite
  Vec3 north{0, 1, 0};                                   // horizontal, model (= IFC) frame
  std::string north_from;                                // where the north came from

  ObjModel model;                           // polygons in metres, materials with their Kd
  std::vector<ImportedMaterial> materials;  // parallel to model.materials
  std::vector<RoomOutline> rooms;           // one per IfcSpace with a footprint

  std::map<std::string, int> imported;       // elements per IFC class
  std::map<std::string, int> not_geometry;   // spaces, openings, ... per IFC class
  std::vector<ImportNote> not_imported;      // elements without usable geometry
  std::vector<ImportNote> without_material;  // imported, grey by default
  std::vector<ImportNote> notes;             // other things worth knowing
  std::map<std::string, int> storeys;        // storey name -> its spaces
  int windows = 0, glazing_polygons = 0;
  int openings = 0;  // IfcRelVoidsElement: openings the library cut from their elements
};

// Reads an IFC4 file. Throws InputError "file:line: what" (or the entity id) for a file that
// is not well-formed STEP, has a dangling reference or another schema, or has no geometry.
IfcImport import_ifc(const std::filesystem::path& file);

// The report: what was imported and what not. As JSON for --report, as text for a terminal.
std::string import_report_json(const IfcImport& import);
std::string import_report_text(const IfcImport& import);

// Writes DIR/model.obj, DIR/model.mtl and DIR/scene.json (each atomically); returns them.
std::vector<std::filesystem::path> write_imported_scene(const IfcImport& import,
                                                        const std::filesystem::path& dir);

}  // namespace ca
