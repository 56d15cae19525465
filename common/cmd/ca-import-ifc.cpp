// ca-import-ifc: an IFC4 model -> DIR/scene.json with its OBJ/MTL geometry, and a report of what
// was imported and what not (docs/ifc-import.md).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <string>

#include "common/base/tool_main.h"
#include "common/file/atomic_write.h"
#include "common/scene/ifc/ifc_import.h"

namespace {

int run(const std::filesystem::path& ifc, const std::filesystem::path& out_dir,
        const std::string& report_file) {
  const ca::IfcImport import = ca::import_ifc(ifc);
  std::fputs(ca::import_report_text(import).c_str(), stdout);
  for (const std::filesystem::path& f : ca::write_imported_scene(import, out_dir))
    std::printf("wrote %s\n", f.c_str());
  if (!report_file.empty()) {
    const std::string json = ca::import_report_json(import);
    ca::write_file_atomically(report_file, [&](std::ostream& out) { out << json; });
    std::printf("wrote %s\n", report_file.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Imports an IFC4 model: building elements (walls with their openings cut, slabs, roofs, "
      "doors, windows, ...) as OBJ/MTL with one material per IFC material or surface style, "
      "windows as glazing, spaces as rooms, site and north from the file, in metres from the "
      "file's length unit; writes OUT_DIR/scene.json, model.obj and model.mtl and reports what "
      "was imported and what not."};
  std::string ifc, out_dir, report;
  app.add_option("MODEL", ifc, "the IFC file (STEP, IFC4)")->required();
  app.add_option("-o,--out", out_dir, "folder to write scene.json, model.obj and model.mtl into")
      ->required();
  app.add_option("--report", report, "also write the report as JSON to this file");
  return ca::tool_main("ca-import-ifc", app, argc, argv, [&] { return run(ifc, out_dir, report); });
}
