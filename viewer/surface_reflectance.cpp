#include "viewer/surface_reflectance.h"

#include <stb/stb_image.h>

#include <memory>

#include "common/colour/colour.h"
#include "common/file/json_reader.h"

namespace ca {

namespace {

constexpr const char* kChannel[3] = {"red", "green", "blue"};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Rgb read_colour(const JsonNode& node) {
  if (node.json().is_string()) {
    try {
      return parse_hex_colour(node.string());
    } catch (const InputError& e) {
      node.fail(node.label() + ": " + e.what());
    }
  }
  if (!node.json().is_array())
    node.fail(node.label() + " must be a linear [r, g, b] or an sRGB \"#rrggbb\", got " +
              json_type_phrase(node.json()));
  const std::array<double, 3> v = node.triple();
  for (int c = 0; c < 3; ++c)
    if (v[c] < 0 || v[c] > 1)
      node.fail(node.label() + ": reflectance " + format_number(v[c]) + " (" + kChannel[c] +
                ") must be in 0..1");
  return {v[0], v[1], v[2]};
}

std::vector<Rgb> model_reflectances(const Model& model) {
  std::vector<Rgb> r;
  for (const ModelMaterial& m : model.materials) r.push_back(m.reflectance);
  return r;
}

}  // namespace

SurfaceReflectance SurfaceReflectance::load(const std::string& path, const Model& model, int width,
                                            int height) {
  SurfaceReflectance s;
  s.per_material_ = model_reflectances(model);
  s.width_ = width;
  if (path.empty()) {
    s.description_ = "the model's materials";
    return s;
  }
  if (ends_with(path, ".png") || ends_with(path, ".PNG")) {
    int w = 0, h = 0, channels = 0;
    const std::unique_ptr<stbi_us, void (*)(void*)> pixels(
        stbi_load_16(path.c_str(), &w, &h, &channels, 3), stbi_image_free);
    if (!pixels)
      throw InputError(FileLoc{path}, std::string("cannot read the PNG: ") + stbi_failure_reason());
    if (w != width || h != height)
      throw InputError(FileLoc{path}, "the reflectance image is " + std::to_string(w) + "x" +
                                          std::to_string(h) + " but the projector is " +
                                          std::to_string(width) + "x" + std::to_string(height) +
                                          "; it must be in projector pixels");
    s.per_pixel_.resize(std::size_t(w) * h);
    for (std::size_t i = 0; i < s.per_pixel_.size(); ++i)
      for (int c = 0; c < 3; ++c)
        s.per_pixel_[i][c] = srgb_decode(pixels.get()[3 * i + c] / 65535.0);
    s.description_ = "per pixel from " + path;
    return s;
  }
  if (!ends_with(path, ".json"))
    throw InputError(
        FileLoc{path},
        "surface reflectance must be a .json map (material → colour) or a .png per pixel");
  const JsonDocument doc{std::filesystem::path(path)};
  const JsonNode root = doc.root();
  if (!root.json().is_object())
    root.fail(
        "surface reflectances must be a JSON object {\"material\": [r, g, b] | \"#rrggbb\", ...}, "
        "got " +
        json_type_phrase(root.json()));
  std::vector<std::string> names;
  for (const ModelMaterial& m : model.materials) names.push_back(m.name);
  int named = 0;
  for (const auto& [name, node] : root.members()) {
    std::size_t k = 0;
    while (k < names.size() && names[k] != name) ++k;
    if (k == names.size())
      node.fail("no material " + quote(name) + " in the model" + did_you_mean(name, names) +
                "; materials: " + join(names));
    if (model.materials[k].kind != MaterialKind::Diffuse)
      node.fail("material " + quote(name) + " is " + to_string(model.materials[k].kind) +
                "; only diffuse surfaces take projected light");
    s.per_material_[k] = read_colour(node);
    ++named;
  }
  s.description_ =
      "per material from " + path + " (" + std::to_string(named) + " named, the rest as modelled)";
  return s;
}

Rgb SurfaceReflectance::at(std::uint32_t material, int x, int y) const {
  if (!per_pixel_.empty()) return per_pixel_[std::size_t(y) * width_ + x];
  CA_CHECK_LT(material, per_material_.size());
  return per_material_[material];
}

}  // namespace ca
