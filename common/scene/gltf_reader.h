// glTF 2.0 (.gltf with its buffers, or .glb) -> the same polygon model the OBJ reader gives
// (common/scene/obj_reader.h), so that the scene loader treats both alike.
//
// Read through tinygltf (Debian's libtinygltf): the triangles of every mesh primitive of the
// nodes of the default scene (or of every root node when the file has no scene), with each
// node's transform (matrix, or translation · rotation · scale) applied in double down the
// node tree; a transform that mirrors (negative determinant) has its triangles' winding
// reversed, as the glTF specification says. Modes TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN;
// indexed or not. Positions stay in glTF's frame: metres, +Y up, the front of the asset
// towards +Z (scene.json's default frame for a model with "up": "y" and north -z).
//
// Materials: a primitive's material by its name (unnamed ones "material_N", N its index; a
// name used by two materials gets "_N" on the second), its pbrMetallicRoughness
// baseColorFactor's RGB (linear, as glTF defines it) as the MTL Kd would be; primitives without
// a material get "default". Textures, alpha, emission and extensions are ignored (a warning
// says which). Every problem is an InputError naming the file and the mesh, primitive,
// accessor or buffer view: broken JSON, a missing buffer, an accessor or buffer view reaching
// past its data, a non-triangle mode, an index that names no vertex, non-finite positions.
#pragma once

#include <filesystem>
#include <string>

#include "common/scene/obj_reader.h"

namespace ca {

// True for a ".gltf" or ".glb" path (any case).
bool is_gltf_path(const std::filesystem::path& file);

// Reads the glTF file. Each triangle becomes a 3-vertex polygon (line 0: glTF has no lines
// to name); ObjModel::library holds one entry per material used, with its baseColorFactor
// as kd.
ObjModel read_gltf(const std::filesystem::path& file);

}  // namespace ca
