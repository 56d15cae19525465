#include "viewer/gltf_export.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "common/base/error.h"
#include "common/colour/colour.h"
#include "common/file/atomic_write.h"
#include "common/light/sky_dome.h"
#include "viewer/headless.h"

namespace ca {

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// glTF's frame (+Y up, north −Z) from the world frame (x east, y north, z up).
Vec3 to_gltf(const Vec3& world) { return {world.x, world.z, -world.y}; }

// Appends floats to the buffer and makes a view and an accessor of them.
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model* g) : g_(g) {}

  // `values` holds count × components floats; min/max are written when asked (POSITION needs
  // them).
  int add_floats(const std::vector<float>& values, int components, bool with_bounds) {
    const std::size_t offset = bytes_.size();
    bytes_.resize(offset + values.size() * sizeof(float));
    std::memcpy(bytes_.data() + offset, values.data(), values.size() * sizeof(float));
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = offset;
    view.byteLength = values.size() * sizeof(float);
    view.target = TINYGLTF_TARGET_ARRAY_BUFFER;
    g_->bufferViews.push_back(view);
    tinygltf::Accessor a;
    a.bufferView = int(g_->bufferViews.size()) - 1;
    a.byteOffset = 0;
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.count = values.size() / std::size_t(components);
    a.type = components == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_SCALAR;
    if (with_bounds) {
      a.minValues.assign(std::size_t(components), std::numeric_limits<double>::max());
      a.maxValues.assign(std::size_t(components), std::numeric_limits<double>::lowest());
      for (std::size_t i = 0; i < values.size(); ++i) {
        const std::size_t c = i % std::size_t(components);
        a.minValues[c] = std::min(a.minValues[c], double(values[i]));
        a.maxValues[c] = std::max(a.maxValues[c], double(values[i]));
      }
    }
    g_->accessors.push_back(a);
    return int(g_->accessors.size()) - 1;
  }

  std::vector<unsigned char> take() { return std::move(bytes_); }

 private:
  tinygltf::Model* g_;
  std::vector<unsigned char> bytes_;
};

void push3(std::vector<float>* v, const Vec3& p) {
  v->push_back(float(p.x));
  v->push_back(float(p.y));
  v->push_back(float(p.z));
}
void push3(std::vector<float>* v, const Rgb& c) {
  v->push_back(float(c.r));
  v->push_back(float(c.g));
  v->push_back(float(c.b));
}

tinygltf::Material gltf_material(const ModelMaterial& m, const Rgb& reflectance,
                                 double transmittance) {
  tinygltf::Material out;
  out.name = m.name;
  double alpha = 1;
  if (m.kind == MaterialKind::Glazing) {
    alpha = 1 - transmittance;
    out.alphaMode = "BLEND";
    out.doubleSided = true;
  }
  out.pbrMetallicRoughness.baseColorFactor = {reflectance.r, reflectance.g, reflectance.b, alpha};
  out.pbrMetallicRoughness.metallicFactor = 0;
  out.pbrMetallicRoughness.roughnessFactor = 1;
  return out;
}

// The model's centre in glTF's frame: the nodes' translation.
Vec3 centre_of(const Model& model) {
  Vec3 lo(std::numeric_limits<double>::max()), hi(std::numeric_limits<double>::lowest());
  for (const Vec3& v : model.vertices) {
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
  }
  return model.vertices.empty() ? Vec3(0) : to_gltf(0.5 * (lo + hi));
}

tinygltf::Model build(const Model& model, const MaterialState& materials,
                      const Evaluation& evaluation, const DisplayMapping& display,
                      const std::string& description, GltfExportSummary* summary) {
  tinygltf::Model g;
  g.asset.version = "2.0";
  g.asset.generator = "Colored Architecture ca-view";
  g.asset.extras = tinygltf::Value(tinygltf::Value::Object{
      {"light", tinygltf::Value(description)}, {"display", tinygltf::Value(display.describe())}});
  const Vec3 centre = centre_of(model);
  BufferBuilder buffer(&g);
  tinygltf::Scene scene;
  for (std::uint32_t m = 0; m < model.materials.size(); ++m) {
    std::vector<float> positions, normals, colours, radiance;
    for (std::size_t p = 0; p < model.patch_count(); ++p) {
      if (model.patch_material[p] != m) continue;
      const Rgb l = evaluation.patch_radiosity[p] / kPi;
      const Rgb shown = srgb_decode(display.display(l));
      for (std::uint32_t v : model.patch_vertices[p]) {
        push3(&positions, to_gltf(model.vertices[v]) - centre);
        push3(&normals, to_gltf(model.patch_normal[p]));
        push3(&colours, shown);
        push3(&radiance, l);
      }
    }
    if (positions.empty()) continue;
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = buffer.add_floats(positions, 3, true);
    prim.attributes["NORMAL"] = buffer.add_floats(normals, 3, false);
    prim.attributes["COLOR_0"] = buffer.add_floats(colours, 3, false);
    prim.attributes["_RADIANCE"] = buffer.add_floats(radiance, 3, false);
    g.materials.push_back(
        gltf_material(model.materials[m], materials.reflectance[m], materials.transmittance[m]));
    prim.material = int(g.materials.size()) - 1;
    tinygltf::Mesh mesh;
    mesh.name = model.materials[m].name;
    mesh.primitives.push_back(prim);
    g.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = model.materials[m].name;
    node.mesh = int(g.meshes.size()) - 1;
    node.translation = {centre.x, centre.y, centre.z};
    g.nodes.push_back(node);
    scene.nodes.push_back(int(g.nodes.size()) - 1);
    summary->triangles += positions.size() / 9;
  }
  summary->nodes = g.nodes.size();
  g.scenes.push_back(scene);
  g.defaultScene = 0;
  tinygltf::Buffer b;
  b.data = buffer.take();
  summary->bytes = b.data.size();
  g.buffers.push_back(std::move(b));
  return g;
}

std::string serialise(const tinygltf::Model& g, bool binary) {
  tinygltf::TinyGLTF writer;
  std::ostringstream s;
  if (!writer.WriteGltfSceneToStream(&g, s, !binary, binary))
    throw InternalError("tinygltf could not serialise the glTF model");
  return s.str();
}

}  // namespace

void check_gltf_path(const std::string& path, const char* flag) {
  const std::string ext = lower_extension(path);
  if (ext != ".glb" && ext != ".gltf")
    throw InputError(std::string(flag) + ": \"" + path +
                     "\" must end in .glb (binary glTF) or .gltf (JSON with a .bin beside it)");
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw InputError(std::string(flag) + ": cannot write \"" + path + "\": no folder " +
                     parent.string());
}

GltfExportSummary write_gltf(const Model& model, const MaterialState& materials,
                             const Evaluation& evaluation, const DisplayMapping& display,
                             const std::string& description, const std::string& path) {
  CA_CHECK_EQ(evaluation.patch_radiosity.size(), model.patch_count());
  CA_CHECK_EQ(materials.reflectance.size(), model.materials.size());
  GltfExportSummary summary;
  tinygltf::Model g = build(model, materials, evaluation, display, description, &summary);
  if (lower_extension(path) == ".glb") {
    const std::string bytes = serialise(g, true);
    write_file_atomically(path, [&](std::ostream& out) { out << bytes; });
    return summary;
  }
  // .gltf: the buffer as STEM.bin beside it; tinygltf's stream writer embeds it, so the
  // JSON's buffer gets the file's name instead.
  const std::filesystem::path bin = std::filesystem::path(path).replace_extension(".bin");
  const std::vector<unsigned char>& data = g.buffers[0].data;
  write_file_atomically(bin, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size()));
  });
  nlohmann::json json = nlohmann::json::parse(serialise(g, false));
  json["buffers"][0]["uri"] = bin.filename().string();
  const std::string text = json.dump(1);
  write_file_atomically(path, [&](std::ostream& out) { out << text << '\n'; });
  return summary;
}

GltfExportSummary export_gltf(const ScreenshotRequest& shot, const std::string& path,
                              std::ostream* log) {
  check_gltf_path(path, "--export-gltf");
  if (shot.render.quantity != DisplayQuantity::Colour)
    throw InputError("--export-gltf writes the colours of the view; leave out --false-colour");
  const auto t0 = std::chrono::steady_clock::now();
  HeadlessView headless(shot.file, log);
  headless.evaluate(shot.eval);
  const Model& tables = headless.tables();
  const Camera camera = make_camera(tables, shot.view, double(shot.width) / shot.height);
  RenderInfo info;
  const Image image =
      headless.renderer().render(camera, shot.width, shot.height, shot.render, &info);
  if (!shot.png.empty()) write_png(image, shot.png);
  const Evaluation evaluation = headless.evaluator().read_back();
  const GltfExportSummary summary = write_gltf(tables, headless.materials(), evaluation,
                                               info.display, describe(headless.daylight()), path);
  if (log) {
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    *log << "ca-view: glTF of " << summary.triangles << " patches in " << summary.nodes
         << " nodes (one per material), " << info.display.describe() << "; wrote " << path << " in "
         << ms << " ms\n";
  }
  return summary;
}

}  // namespace ca
