// The material and light choices of ca-eval, ca-reference and ca-view (README.md, "Tools"), parsed
// from their common flags and applied to a Model.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/evaluation/evaluator.h"
#include "common/evaluation/model.h"
#include "common/evaluation/variant.h"

namespace CLI {
class App;
}

namespace ca {

// The flags as given, before they meet a model.
struct EvalRequest {
  std::vector<std::string> materials;       // NAME=#rrggbb | NAME=r,g,b (linear)
  std::vector<std::string> transmittances;  // NAME=t
  std::vector<std::string> emitters;        // NAME=SCALE
  std::optional<double> ground_reflectance;
  int sky = 12;
  std::optional<std::string> sun;   // ALT,AZ
  std::optional<std::string> date;  // YYYY-MM-DD (local, the site's time zone)
  std::optional<std::string> time;  // HH:MM[:SS]
  bool no_sun = false;
  double diffuse_illuminance = 10000;     // lx
  std::optional<double> sun_illuminance;  // lx, direct normal
  bool no_tail = false;

  // Registers the flags on a CLI11 app.
  void add_flags(CLI::App& app);

  // Applies the material flags. Throws InputError naming the flag and what is wrong
  // (unknown material — with the list of known ones —, a value outside [0, 1], ...).
  MaterialState material_state(const Model& model) const;
  // The daylight: sun from --sun, or from --date/--time at the model's site (noon of the
  // March equinox when neither is given), sky tint D65, sun tint from its altitude's CCT.
  Daylight daylight(const Model& model) const;
  // The same as the user's choice (date and time kept, for the viewer's daylight panel).
  LightChoice light_choice(const Model& model) const;
};

// The files of ca-eval and ca-reference: the model to read and the CSV tables to write.
struct EvalOutputs {
  std::string file;        // the precomputed .h5 (positional, required)
  std::string patch_csv;   // --out (empty: none)
  std::string sensor_csv;  // --sensors (empty: none)

  void add_flags(CLI::App& app);
};

// ca-eval's calculation grids (docs/scene-format.md, "grids"): their numbers to a CSV file.
struct GridRequest {
  std::string csv;         // --grids (empty: none)
  double target_lx = 300;  // --grid-target

  void add_flags(CLI::App& app);
  // Throws InputError for a target that is not a positive illuminance.
  void check() const;
};

// "2026-06-21 15:00 at 50.98 N 11.33 E" style description of the light, for logs.
std::string describe(const Daylight& daylight);

}  // namespace ca
