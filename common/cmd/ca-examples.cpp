// ca-examples: writes the example scenes (window room, Cornell box, furnace) or a procedural
// storey into a folder, as OBJ + MTL + scene.json.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/base/tool_main.h"
#include "common/scene/example_scenes.h"
#include "common/scene/patches.h"
#include "common/scene/scene.h"

namespace {

void report_patches(const std::filesystem::path& scene_file) {
  const ca::Scene scene = ca::load_scene(scene_file);
  const ca::PatchMesh patches = ca::make_patches(scene);
  std::printf("  %zu triangles in, %zu patches out\n", scene.mesh.triangles.size(), patches.size());
}

int run(const std::filesystem::path& out_dir, std::optional<int> storey, std::optional<int> storeys,
        const std::filesystem::path& cornell_source, bool count) {
  std::vector<ca::ExampleScene> scenes;
  if (storeys) {
    scenes.push_back(ca::building_example(*storeys, storey.value_or(18)));
  } else if (storey) {
    scenes.push_back(ca::storey_example(*storey));
  } else {
    // The Cornell box first: it is the one that can fail (its source files missing).
    scenes.push_back(ca::cornell_box_example(cornell_source));
    scenes.push_back(ca::window_room_example());
    scenes.push_back(ca::furnace_example());
  }
  for (const ca::ExampleScene& s : scenes) {
    const std::filesystem::path folder = out_dir / s.name;
    for (const std::filesystem::path& f : ca::write_example(s, folder))
      std::printf("%s\n", f.c_str());
    if (count) report_patches(folder / "scene.json");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Writes the example scenes into OUT_DIR/<name>/ (OBJ + MTL + scene.json): "
      "window-room (the paper's Figure 1), cornell-box and furnace; or, with --storey, "
      "only a storey of N rooms along a corridor; with --storeys, only a building of such "
      "storeys stacked."};
  std::string out_dir, cornell_source = CA_CORNELL_SOURCE;
  std::optional<int> storey, storeys;
  bool count = false;
  app.add_option("OUT_DIR", out_dir, "folder to write the scene folders into")->required();
  app.add_option("--storey", storey,
                 "write only storey-N/: N rooms (3.0 x 3.6 x 2.7 m) either side of a corridor");
  app.add_option("--storeys", storeys,
                 "write only building-SxR/: S storeys of the storey (R rooms each: --storey, "
                 "default 18) stacked, each room's wall towards the corridor its own material");
  app.add_option("--cornell-source", cornell_source,
                 "folder holding CornellBox-Original.obj and .mtl to copy (default: the "
                 "project's examples/cornell-box)");
  app.add_flag("--count-patches", count, "load each written scene and print its patch count");
  return ca::tool_main("ca-examples", app, argc, argv,
                       [&] { return run(out_dir, storey, storeys, cornell_source, count); });
}
