// A design variant (README.md, "alternative variants"): the materials and the light a
// designer chose, saved as JSON so that variants can be switched, compared and reloaded.
//
//   { "format": "colored-architecture-variant", "version": 1, "name": "warm jamb",
//     "materials": { "jamb": { "rgb": [0.8, 0.3, 0.05] }, "glass": { "transmittance": 0.7 },
//                    "lamp": { "scale": 0.5 } },
//     "ground_reflectance": 0.2,
//     "light": { "sky": 12, "date": "2026-06-21", "time": "15:00:00",
//                "site": { "latitude": 50.98, "longitude": 11.33, "timezone": 1, "elevation": 0 },
//                "sun": true, "diffuse_illuminance": 10000, "sun_illuminance": 70000 } }
//
// "rgb" is linear reflectance; "hex" ("#rrggbb", sRGB) may be given instead. A fixed sun
// position replaces date and time: "sun_position": { "altitude": 30, "azimuth": 180 }.
// "sun_illuminance" absent: the clear-sky model at the sun's altitude. Materials not named
// keep the file's values.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "common/evaluation/evaluator.h"
#include "common/evaluation/model.h"
#include "common/light/cie_sky.h"
#include "common/light/sun.h"

namespace ca {

// The daylight as the user sets it (the Daylight of the evaluator follows from it).
struct LightChoice {
  int sky_type = 12;
  std::optional<AltitudeAzimuth> sun_position;  // fixed; else the sun of date and time at the site
  LocalDate date{2026, 3, 20};
  LocalTime time{12, 0, 0};
  Site site;
  bool sun = true;
  double diffuse_lx = 10000;
  std::optional<double> sun_normal_lx;

  // InputError for an invalid sky type or illuminance. Sky tint D65, sun tint from the sun's
  // altitude.
  Daylight daylight() const;
  AltitudeAzimuth sun_altitude_azimuth() const;
  bool operator==(const LightChoice&) const;
};

struct DesignState {
  std::string name;
  MaterialState materials;
  LightChoice light;
};

std::string variant_json_text(const Model& model, const DesignState& state);
// Written atomically; InputError naming the path on failure.
void save_variant(const std::filesystem::path& path, const Model& model, const DesignState& state);
// InputError with file:line for bad JSON, unknown fields or materials, values out of range,
// and edits of materials the precompute fixed.
DesignState load_variant(const std::filesystem::path& path, const Model& model);
DesignState parse_variant(const std::string& file_name, const std::string& text,
                          const Model& model);

// The index of material `name`; InputError naming `what` and the known materials otherwise.
std::uint32_t find_material(const Model& model, const std::string& name, const std::string& what);
// InputError unless every value the equations fixed keeps its precomputed value.
void check_fixed_materials(const Model& model, const MaterialState& state);

}  // namespace ca
