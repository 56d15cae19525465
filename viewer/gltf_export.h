// glTF 2.0 out (docs/viewer.md "glTF export"): the evaluated model as a file that Blender, a
// web viewer or a phone opens (ca-view FILE --export-gltf out.glb | out.gltf).
//
// One node per material, named after it, holding one mesh of that material's patches (three
// vertices per patch, in patch order, flat: every corner of a patch carries the patch's
// values) and one glTF material, also named after it, with the material's reflectance as
// baseColorFactor (metallic 0, roughness 1; glazing with alpha 1 − τ and alphaMode BLEND).
// Per vertex:
//   POSITION   the patch corner in glTF's frame: metres, +Y up, north −Z (glTF (x, y, z) =
//              world (x, z, −y); a scene.json with the defaults reads it back into the same
//              world frame), relative to the node's translation (the model's centre, kept in
//              double in the JSON) so that float keeps millimetres far from the origin;
//   NORMAL     the patch's normal;
//   COLOR_0    the colour the viewer shows for the patch (flat shading, the view's display
//              model: perceived or photographic), as glTF's linear values: decoding the
//              viewer's sRGB, so a glTF viewer that encodes its output shows the same sRGB;
//   _RADIANCE  the patch's linear radiance B/π, cd/m² per channel (linear sRGB primaries).
// A glTF viewer multiplies COLOR_0 by baseColorFactor; the materials carry the reflectance so
// that the file reads back as geometry with its colours (common/scene/gltf_reader.h).
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>

#include "common/evaluation/evaluator.h"
#include "common/evaluation/model.h"
#include "viewer/display_model.h"
#include "viewer/screenshot_request.h"

namespace ca {

// ".glb" (one binary file) or ".gltf" (JSON and STEM.bin beside it); InputError naming the
// flag for any other extension or a folder that does not exist.
void check_gltf_path(const std::string& path, const char* flag);

struct GltfExportSummary {
  std::size_t nodes = 0;      // materials with patches
  std::size_t triangles = 0;  // = the model's patches
  std::size_t bytes = 0;      // of the binary buffer
};

// Writes the model's patches with the evaluation's radiosity (lm/m²) drawn in `display`.
// `materials` gives the reflectances and transmittances of the current design. Every file is
// written under a temporary name and renamed (the .bin before the .gltf that names it).
GltfExportSummary write_gltf(const Model& model, const MaterialState& materials,
                             const Evaluation& evaluation, const DisplayMapping& display,
                             const std::string& description, const std::string& path);

// The whole headless job: opens shot.file, evaluates shot.eval, draws shot.view at shot.width
// × shot.height with shot.render (its display model is the export's; false colour is refused)
// and writes `path`. Progress goes to `log` (may be null).
GltfExportSummary export_gltf(const ScreenshotRequest& shot, const std::string& path,
                              std::ostream* log);

}  // namespace ca
