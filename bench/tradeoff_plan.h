// The settings bench-tradeoff sweeps (docs/tradeoff.md): each knob varied alone around the default
// preset, plus the three presets; not the cross product. The storey (50,000+ patches) gets
// fewer settings: its default precompute alone takes minutes on two cores.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ca {

struct SweepSetting {
  std::string name;                // row label, e.g. "rays 64"
  std::string knob;                // "preset", "patch size", "rays", "sky level", ...
  std::string preset = "default";  // --preset of the precompute
  std::vector<std::string> flags;  // further ca-precompute flags
  bool tail_closure = true;        // an evaluation option: needs no precompute of its own
  std::string file_of;             // non-empty: evaluate the file of that setting instead

  bool is_preset() const { return knob == "preset"; }
};

struct SweepScene {
  std::string name;
  std::filesystem::path scene_file;
  int cases = 8;  // random material + daylight choices, the same for every setting
  std::vector<SweepSetting> settings;
};

enum class SweepSize { Quick, Full };

struct SweepScenePaths {
  std::filesystem::path cornell_box;  // scene.json files
  std::filesystem::path window_room;
  std::filesystem::path storey;
};

// The scenes and settings of one sweep. `cases` and `storey_cases` set the case counts of
// a full sweep; the quick one uses 2. Reads the scenes' global patch sizes (InputError if a
// scene can't be read).
std::vector<SweepScene> sweep_plan(SweepSize size, const SweepScenePaths& paths, int cases,
                                   int storey_cases);

}  // namespace ca
