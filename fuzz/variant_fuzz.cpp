// A design variant (JSON) against a small model with an editable, a fixed and a glazing
// material.
#include <string>

#include "common/base/error.h"
#include "common/evaluation/variant.h"
#include "fuzz/fuzz_target.h"

namespace {

ca::Model small_model() {
  ca::Model m;
  m.site = ca::Site{50.98, 11.33, 1, 200};
  ca::ModelMaterial wall;
  wall.name = "wall";
  wall.reflectance = ca::Rgb(0.8, 0.8, 0.78);
  wall.reflectance_variable = 0;
  ca::ModelMaterial facade;
  facade.name = "facade";
  facade.editable = false;
  facade.reflectance = ca::Rgb(0.45, 0.42, 0.38);
  ca::ModelMaterial glass;
  glass.name = "glass";
  glass.kind = ca::MaterialKind::Glazing;
  glass.transmittance = 0.8;
  glass.transmittance_variable = 1;
  m.materials = {wall, facade, glass};
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ca::Model model = small_model();
  try {
    ca::parse_variant("v.json", std::string(reinterpret_cast<const char*>(data), size), model);
  } catch (const ca::InputError&) {
  }
  return 0;
}
