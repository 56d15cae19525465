// Wavefront OBJ and MTL text -> polygons and material definitions, each with its source line.
//
// Our own reader rather than tinyobjloader: the installed tinyobjloader is the float build,
// which moves a vertex at y = 5600000.456 (a UTM northing) to 5600000.5; and it gives no line
// numbers for faces, turns "nan" into 0 and keeps out-of-range face indices with only a
// warning. Positions here are parsed in double and every problem is an InputError with the
// OBJ/MTL line.
//
// Read: v (x y z, optional w or r g b ignored), f (v, v/vt, v//vn, v/vt/vn; negative indices
// count back from the latest vertex), usemtl, mtllib (relative to the OBJ's folder). Ignored:
// vt, vn (orientation comes from the winding), g, o, s and the other grouping/display
// statements; l and p (no area) and free-form geometry are ignored with a warning.
// MTL: newmtl, Kd, Ke; everything else (Ka, Ks, Ns, d, maps, ...) is ignored.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/error.h"
#include "common/base/types.h"

namespace ca {

// What faces before any `usemtl` are made of.
inline constexpr const char* kDefaultMaterialName = "default";

struct MtlMaterial {
  std::string name;
  FileLoc defined_at;     // its newmtl line
  std::optional<Rgb> kd;  // as written: linear values, not yet range-checked
  FileLoc kd_at;
  std::optional<Rgb> ke;
  FileLoc ke_at;
};

struct ObjPolygon {
  std::uint32_t first = 0;     // into ObjModel::polygon_vertices
  std::uint32_t count = 0;     // >= 3
  std::uint32_t material = 0;  // into ObjModel::materials
  int line = 0;
};

struct ObjModel {
  std::string file;                             // as used in messages
  std::vector<Vec3> positions;                  // model coordinates, as written
  std::vector<std::uint32_t> polygon_vertices;  // 0-based indices into positions, checked
  std::vector<ObjPolygon> polygons;
  // Materials that faces use, in order of first use, with the line of that first face.
  std::vector<std::string> materials;
  std::vector<FileLoc> material_first_use;
  std::vector<MtlMaterial> library;  // every newmtl of every mtllib, in file order
  std::vector<std::string> warnings;

  const MtlMaterial* find_library_material(const std::string& name) const;
};

// Parses the OBJ text of `file` (named in messages; its folder is where mtllib files are
// looked for) and reads the MTL files it names. Throws InputError (file:line: what) for an
// MTL file that can't be read, a malformed or non-finite number, a face with fewer than 3
// vertices or an index that names no vertex. Kd/Ke values are range-checked by the caller,
// only for the materials it uses.
ObjModel read_obj(const std::filesystem::path& file, std::string_view text);

}  // namespace ca
