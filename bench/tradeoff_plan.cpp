#include "bench/tradeoff_plan.h"

#include <cstdio>

#include "common/scene/scene.h"

namespace ca {
namespace {

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

SweepSetting preset(const std::string& name) { return {name, "preset", name, {}, true, {}}; }

SweepSetting knob(const std::string& knob_name, const std::string& label, const std::string& flag,
                  const std::string& value) {
  return {label, knob_name, "default", {flag, value}, true, {}};
}

SweepSetting tail_off() { return {"tail off", "tail closure", "default", {}, false, "default"}; }

// Every knob alone around the default preset, one step each (the cheaper direction where
// the other is measured by a preset: final has more rays and a finer tolerance).
std::vector<SweepSetting> small_scene_settings(double patch_size) {
  std::vector<SweepSetting> s = {preset("draft"), preset("default"), preset("final")};
  s.push_back(knob("patch size", "patch " + number(2 * patch_size) + " m", "--patch-size",
                   number(2 * patch_size)));
  s.push_back(knob("rays", "rays 64", "--rays", "64"));
  for (int level : {4, 5})
    s.push_back(knob("sky level", "sky level " + std::to_string(level), "--sky-level",
                     std::to_string(level)));
  for (int d : {4, 12}) {
    SweepSetting b =
        knob("bounces", "bounces " + std::to_string(d), "--bounces", std::to_string(d));
    b.flags.insert(b.flags.end(), {"--exact-bounces", std::to_string(d)});
    s.push_back(b);
  }
  s.push_back(knob("tolerance", "tolerance 1e-2", "--tolerance", "1e-2"));
  s.push_back(tail_off());
  return s;
}

// Stored symbolic bounces, where the transfer level matters: 3 of 4 bounces exact, the 4th
// as terms over transfer-level sky nodes. Measured once on the Cornell box: level 2 takes
// 87 s and 1.9 GB, level 3 217 s and 6.3 GB (2 cores, load 5), so only levels 1 and 2,
// and only on the window room.
std::vector<SweepSetting> symbolic_settings() {
  std::vector<SweepSetting> s;
  for (int level : {2, 1}) {
    SweepSetting t = knob(level == 2 ? "exact bounces" : "transfer level",
                          "exact 3/4, transfer " + std::to_string(level), "--bounces", "4");
    t.flags.insert(t.flags.end(),
                   {"--exact-bounces", "3", "--transfer-level", std::to_string(level)});
    s.push_back(t);
  }
  return s;
}

// The storey: the presets it can afford and the evaluation-only knob.
std::vector<SweepSetting> storey_settings() {
  return {preset("draft"), preset("default"), tail_off()};
}

// A smoke test: tiny precomputes, a few knobs, every code path of the full sweep.
std::vector<SweepSetting> quick_settings() {
  std::vector<SweepSetting> s = {preset("draft")};
  s[0].flags = {"--sky-level", "3", "--rays", "16"};
  SweepSetting rays = knob("rays", "rays 32", "--rays", "32");
  rays.preset = "draft";
  rays.flags.insert(rays.flags.end(), {"--sky-level", "3"});
  s.push_back(rays);
  SweepSetting tail = tail_off();
  tail.file_of = "draft";
  s.push_back(tail);
  return s;
}

}  // namespace

std::vector<SweepScene> sweep_plan(SweepSize size, const SweepScenePaths& paths, int cases,
                                   int storey_cases) {
  if (size == SweepSize::Quick) {
    return {{"cornell-box", paths.cornell_box, 2, quick_settings()},
            {"window-room", paths.window_room, 2, quick_settings()},
            {"storey", paths.storey, 2, quick_settings()}};
  }
  const double cornell = load_scene(paths.cornell_box).patches.size;
  const double room = load_scene(paths.window_room).patches.size;
  std::vector<SweepSetting> room_settings = small_scene_settings(room);
  const std::vector<SweepSetting> symbolic = symbolic_settings();
  room_settings.insert(room_settings.end() - 1, symbolic.begin(), symbolic.end());
  return {{"cornell-box", paths.cornell_box, cases, small_scene_settings(cornell)},
          {"window-room", paths.window_room, cases, room_settings},
          {"storey", paths.storey, storey_cases, storey_settings()}};
}

}  // namespace ca
