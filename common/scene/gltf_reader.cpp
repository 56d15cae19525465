#include "common/scene/gltf_reader.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <map>
#include <set>

#include "common/base/messages.h"

namespace ca {

bool is_gltf_path(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".gltf" || ext == ".glb";
}

namespace {

using glm::dmat4;

// Textures are not read: every image "loads" as nothing, so a missing texture file is no error.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;
}

std::string trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

tinygltf::Model load(const std::filesystem::path& file, const std::string& name) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&skip_image, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const bool ok = ext == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, file.string())
                                : loader.LoadASCIIFromFile(&model, &err, &warn, file.string());
  if (!ok) {
    // tinygltf's messages say what is wrong (broken JSON with its line and column, a missing
    // buffer file with its name).
    throw InputError(FileLoc{name}, "cannot read the glTF file: " + trim(err.empty() ? warn : err));
  }
  return model;
}

// Where a problem is, for messages: 'mesh "wall" (2), primitive 0'.
std::string primitive_label(const tinygltf::Model& g, int mesh, std::size_t primitive) {
  const std::string& name = g.meshes[std::size_t(mesh)].name;
  return "mesh " + (name.empty() ? std::string() : quote(name) + " ") + "(" + std::to_string(mesh) +
         "), primitive " + std::to_string(primitive);
}

// One accessor's elements, checked against its buffer view and buffer.
class AccessorView {
 public:
  AccessorView(const tinygltf::Model& g, int index, const std::string& role,
               const std::string& where, const std::string& file)
      : where_(file, where + ": " + role + " accessor " + std::to_string(index)) {
    if (index < 0 || std::size_t(index) >= g.accessors.size())
      fail("does not exist (the file has " + std::to_string(g.accessors.size()) + " accessors)");
    const tinygltf::Accessor& a = g.accessors[std::size_t(index)];
    if (a.sparse.isSparse) fail("is sparse; sparse accessors are not read");
    if (a.bufferView < 0 || std::size_t(a.bufferView) >= g.bufferViews.size())
      fail("has no buffer view (bufferView " + std::to_string(a.bufferView) + ")");
    const tinygltf::BufferView& view = g.bufferViews[std::size_t(a.bufferView)];
    if (view.buffer < 0 || std::size_t(view.buffer) >= g.buffers.size())
      fail("uses buffer view " + std::to_string(a.bufferView) + ", whose buffer " +
           std::to_string(view.buffer) + " does not exist");
    const std::size_t buffer_size = g.buffers[std::size_t(view.buffer)].data.size();
    if (view.byteOffset > buffer_size || view.byteLength > buffer_size - view.byteOffset)
      fail("uses buffer view " + std::to_string(a.bufferView) + ", which reaches byte " +
           std::to_string(view.byteOffset + view.byteLength) + " of buffer " +
           std::to_string(view.buffer) + ", which has " + std::to_string(buffer_size));
    component_type_ = a.componentType;
    components_ = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
    const int component_size =
        tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
    if (components_ <= 0 || component_size <= 0) fail("has an unknown type or component type");
    element_size_ = std::size_t(components_) * std::size_t(component_size);
    stride_ = view.byteStride != 0 ? view.byteStride : element_size_;
    count_ = a.count;
    // Each element takes at least a byte: larger counts or offsets (which could overflow the
    // sum below) reach past the view.
    if (a.byteOffset > view.byteLength || count_ > view.byteLength ||
        stride_ > view.byteLength + element_size_)
      fail("reaches past buffer view " + std::to_string(a.bufferView) + ", which has " +
           std::to_string(view.byteLength) + " bytes (" + std::to_string(count_) +
           " elements, offset " + std::to_string(a.byteOffset) + ")");
    if (count_ > 0) {
      const std::size_t end = a.byteOffset + stride_ * (count_ - 1) + element_size_;
      if (end > view.byteLength)
        fail("reaches byte " + std::to_string(end) + " of buffer view " +
             std::to_string(a.bufferView) + ", which has " + std::to_string(view.byteLength) +
             " (" + std::to_string(count_) + " elements of " + std::to_string(element_size_) +
             " bytes, stride " + std::to_string(stride_) + ", offset " +
             std::to_string(a.byteOffset) + ")");
    }
    data_ = g.buffers[std::size_t(view.buffer)].data.data() + view.byteOffset + a.byteOffset;
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(FileLoc{where_.first}, where_.second + " " + what);
  }
  std::size_t count() const { return count_; }
  int component_type() const { return component_type_; }
  int components() const { return components_; }

  Vec3 vec3(std::size_t i) const {
    float f[3];
    std::memcpy(f, data_ + i * stride_, sizeof f);
    return Vec3(f[0], f[1], f[2]);
  }
  std::uint32_t index(std::size_t i) const {
    const unsigned char* p = data_ + i * stride_;
    switch (component_type_) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return *p;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        std::uint16_t v;
        std::memcpy(&v, p, sizeof v);
        return v;
      }
      default: {
        std::uint32_t v;
        std::memcpy(&v, p, sizeof v);
        return v;
      }
    }
  }

 private:
  std::pair<std::string, std::string> where_;  // file, what the accessor is
  const unsigned char* data_ = nullptr;
  std::size_t count_ = 0, element_size_ = 0, stride_ = 0;
  int component_type_ = 0, components_ = 0;
};

dmat4 local_transform(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) {
    dmat4 m(1.0);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[c][r] = node.matrix[std::size_t(4 * c + r)];  // column-major
    return m;
  }
  dmat4 t(1.0), r(1.0), s(1.0);
  if (node.translation.size() == 3)
    t[3] = glm::dvec4(node.translation[0], node.translation[1], node.translation[2], 1.0);
  if (node.rotation.size() == 4) {
    const glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    r = glm::mat4_cast(glm::normalize(q));
  }
  if (node.scale.size() == 3) {
    s[0][0] = node.scale[0];
    s[1][1] = node.scale[1];
    s[2][2] = node.scale[2];
  }
  return t * r * s;
}

const char* mode_name(int mode) {
  switch (mode) {
    case TINYGLTF_MODE_POINTS:
      return "POINTS";
    case TINYGLTF_MODE_LINE:
      return "LINES";
    case TINYGLTF_MODE_LINE_LOOP:
      return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP:
      return "LINE_STRIP";
    default:
      return "unknown";
  }
}

class GltfConverter {
 public:
  GltfConverter(const tinygltf::Model& g, std::string file) : g_(g) { out_.file = std::move(file); }

  ObjModel convert() {
    name_materials();
    std::vector<int> roots;
    if (!g_.scenes.empty()) {
      const std::size_t s = g_.defaultScene >= 0 ? std::size_t(g_.defaultScene) : 0;
      if (s >= g_.scenes.size()) fail("the default scene " + std::to_string(s) + " does not exist");
      roots = g_.scenes[s].nodes;
    } else {
      std::set<int> children;
      for (const tinygltf::Node& n : g_.nodes)
        children.insert(n.children.begin(), n.children.end());
      for (int i = 0; i < int(g_.nodes.size()); ++i)
        if (!children.count(i)) roots.push_back(i);
    }
    for (int root : roots) visit(root, dmat4(1.0), 0);
    if (out_.polygons.empty()) fail("the model has no triangles in its scene's nodes");
    if (!ignored_.empty()) {
      std::string list;
      for (const std::string& s : ignored_) list += (list.empty() ? "" : ", ") + s;
      out_.warnings.push_back(out_.file + ": ignored (not used by the lighting model): " + list);
    }
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(FileLoc{out_.file}, what);
  }

  // Unique names for the file's materials.
  void name_materials() {
    std::set<std::string> taken;
    for (std::size_t i = 0; i < g_.materials.size(); ++i) {
      const tinygltf::Material& m = g_.materials[i];
      std::string name = m.name.empty() ? "material_" + std::to_string(i) : m.name;
      if (taken.count(name)) {
        const std::string unique = name + "_" + std::to_string(i);
        out_.warnings.push_back(out_.file + ": material " + std::to_string(i) + " is named " +
                                quote(name) + " like an earlier one; it is called " +
                                quote(unique));
        name = unique;
      }
      taken.insert(name);
      names_.push_back(name);
      if (m.pbrMetallicRoughness.baseColorTexture.index >= 0) ignored_.insert("textures");
      if (m.alphaMode != "OPAQUE") ignored_.insert("alpha");
      if (!m.emissiveFactor.empty() &&
          (m.emissiveFactor[0] > 0 || m.emissiveFactor[1] > 0 || m.emissiveFactor[2] > 0))
        ignored_.insert("emission");
      for (const auto& [ext, value] : m.extensions) ignored_.insert("extension " + ext);
    }
  }

  void visit(int index, const dmat4& parent, std::size_t depth) {
    if (index < 0 || std::size_t(index) >= g_.nodes.size())
      fail("node " + std::to_string(index) + " does not exist (the file has " +
           std::to_string(g_.nodes.size()) + " nodes)");
    if (depth > g_.nodes.size())
      fail("the node tree has a cycle through node " + std::to_string(index));
    const tinygltf::Node& node = g_.nodes[std::size_t(index)];
    const dmat4 transform = parent * local_transform(node);
    if (node.mesh >= 0) {
      if (std::size_t(node.mesh) >= g_.meshes.size())
        fail("node " + std::to_string(index) + " uses mesh " + std::to_string(node.mesh) +
             ", which does not exist");
      add_mesh(node.mesh, transform);
    }
    for (int child : node.children) visit(child, transform, depth + 1);
  }

  void add_mesh(int mesh, const dmat4& transform) {
    const bool mirrored = glm::determinant(glm::dmat3(transform)) < 0;
    const auto& primitives = g_.meshes[std::size_t(mesh)].primitives;
    for (std::size_t p = 0; p < primitives.size(); ++p) {
      const tinygltf::Primitive& prim = primitives[p];
      const std::string where = primitive_label(g_, mesh, p);
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          prim.mode != TINYGLTF_MODE_TRIANGLE_FAN)
        fail(where + ": mode " + std::to_string(prim.mode) + " (" + mode_name(prim.mode) +
             ") has no area; only triangles (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN) are read");
      const auto pos = prim.attributes.find("POSITION");
      if (pos == prim.attributes.end()) fail(where + ": no POSITION attribute");
      const AccessorView positions(g_, pos->second, "POSITION", where, out_.file);
      if (positions.component_type() != TINYGLTF_COMPONENT_TYPE_FLOAT ||
          positions.components() != 3)
        positions.fail("must be VEC3 of FLOAT, as glTF requires for POSITION");
      const std::uint32_t first = static_cast<std::uint32_t>(out_.positions.size());
      for (std::size_t i = 0; i < positions.count(); ++i) {
        const Vec3 p3 = positions.vec3(i);
        if (!std::isfinite(p3.x) || !std::isfinite(p3.y) || !std::isfinite(p3.z))
          positions.fail("has a non-finite coordinate at vertex " + std::to_string(i));
        out_.positions.push_back(Vec3(transform * glm::dvec4(p3, 1.0)));
      }
      const std::vector<std::uint32_t> corners = primitive_indices(prim, positions, where);
      add_triangles(prim, corners, first, mirrored);
    }
  }

  std::vector<std::uint32_t> primitive_indices(const tinygltf::Primitive& prim,
                                               const AccessorView& positions,
                                               const std::string& where) const {
    std::vector<std::uint32_t> sequence;
    if (prim.indices >= 0) {
      const AccessorView indices(g_, prim.indices, "indices", where, out_.file);
      const int t = indices.component_type();
      if (indices.components() != 1 || (t != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                                        t != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                                        t != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
        indices.fail("must be SCALAR of unsigned byte, short or int");
      for (std::size_t i = 0; i < indices.count(); ++i) {
        const std::uint32_t v = indices.index(i);
        if (v >= positions.count())
          indices.fail("names vertex " + std::to_string(v) + " at element " + std::to_string(i) +
                       ", but POSITION has " + std::to_string(positions.count()));
        sequence.push_back(v);
      }
    } else {
      for (std::size_t i = 0; i < positions.count(); ++i)
        sequence.push_back(static_cast<std::uint32_t>(i));
    }
    std::vector<std::uint32_t> triangles;
    const std::size_t n = sequence.size();
    if (prim.mode == TINYGLTF_MODE_TRIANGLES) {
      if (n % 3 != 0)
        fail(where + ": " + std::to_string(n) + " vertices are not a whole number of triangles");
      triangles = sequence;
    } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (std::size_t i = 0; i + 2 < n; ++i) {
        const bool odd = (i % 2) == 1;
        triangles.insert(triangles.end(),
                         {sequence[odd ? i + 1 : i], sequence[odd ? i : i + 1], sequence[i + 2]});
      }
    } else {
      for (std::size_t i = 1; i + 1 < n; ++i)
        triangles.insert(triangles.end(), {sequence[0], sequence[i], sequence[i + 1]});
    }
    return triangles;
  }

  void add_triangles(const tinygltf::Primitive& prim, const std::vector<std::uint32_t>& corners,
                     std::uint32_t first, bool mirrored) {
    const std::uint32_t material = material_slot(prim.material);
    for (std::size_t t = 0; t + 2 < corners.size(); t += 3) {
      ObjPolygon polygon;
      polygon.first = static_cast<std::uint32_t>(out_.polygon_vertices.size());
      polygon.count = 3;
      polygon.material = material;
      out_.polygon_vertices.push_back(first + corners[t]);
      out_.polygon_vertices.push_back(first + corners[mirrored ? t + 2 : t + 1]);
      out_.polygon_vertices.push_back(first + corners[mirrored ? t + 1 : t + 2]);
      out_.polygons.push_back(polygon);
    }
  }

  // The index into ObjModel::materials of glTF material `m` (-1: none), added on first use.
  std::uint32_t material_slot(int m) {
    if (m >= int(g_.materials.size()))
      fail("a primitive uses material " + std::to_string(m) + ", which does not exist");
    const auto found = slots_.find(m);
    if (found != slots_.end()) return found->second;
    const std::uint32_t slot = static_cast<std::uint32_t>(out_.materials.size());
    slots_[m] = slot;
    if (m < 0) {
      // As an MTL entry, so that the OBJ's "faces without usemtl" warning is not given.
      MtlMaterial lib;
      lib.name = kDefaultMaterialName;
      lib.defined_at = FileLoc{out_.file};
      lib.kd = Rgb::gray(0.5);
      lib.kd_at = FileLoc{out_.file};
      out_.library.push_back(lib);
      out_.materials.push_back(kDefaultMaterialName);
      out_.warnings.push_back(out_.file + ": primitives without a material get material " +
                              quote(kDefaultMaterialName) +
                              ", grey 0.5; list it in scene.json \"materials\" to set its colour");
    } else {
      const tinygltf::Material& gm = g_.materials[std::size_t(m)];
      MtlMaterial lib;
      lib.name = names_[std::size_t(m)];
      lib.defined_at = FileLoc{out_.file};
      const std::vector<double>& f = gm.pbrMetallicRoughness.baseColorFactor;
      lib.kd = f.size() >= 3 ? Rgb(f[0], f[1], f[2]) : Rgb(1, 1, 1);
      lib.kd_at = FileLoc{out_.file};
      out_.library.push_back(lib);
      out_.materials.push_back(lib.name);
    }
    out_.material_first_use.push_back(FileLoc{out_.file});
    return slot;
  }

  const tinygltf::Model& g_;
  ObjModel out_;
  std::vector<std::string> names_;  // per glTF material
  std::map<int, std::uint32_t> slots_;
  std::set<std::string> ignored_;
};

}  // namespace

ObjModel read_gltf(const std::filesystem::path& file) {
  const std::string name = file.string();
  const tinygltf::Model g = load(file, name);
  return GltfConverter(g, name).convert();
}

}  // namespace ca
