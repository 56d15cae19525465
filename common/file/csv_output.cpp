#include "common/file/csv_output.h"

#include <cstdio>
#include <ostream>

#include "common/base/error.h"
#include "common/file/atomic_write.h"

namespace ca {

namespace {

std::string row(const char* format, auto... values) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, values...);
  return buf;
}

}  // namespace

std::string csv_field(std::string_view text) {
  const bool plain = text.find_first_of(",\"\r\n") == std::string_view::npos &&
                     (text.empty() || (text.front() != ' ' && text.back() != ' '));
  if (plain) return std::string(text);
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + '"';
}

void write_patch_csv(const std::filesystem::path& path, const Model& model, const Evaluation& e) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "patch,material,area,cx,cy,cz,nx,ny,nz,E_r,E_g,E_b,illuminance_lx,B_r,B_g,B_b,"
           "luminance_cdm2\n";
    for (std::size_t i = 0; i < model.patch_count(); ++i) {
      const Vec3& c = model.patch_centroid[i];
      const Vec3& n = model.patch_normal[i];
      const Rgb& h = e.patch_irradiance[i];
      const Rgb& b = e.patch_radiosity[i];
      out << i << ',' << csv_field(model.materials[model.patch_material[i]].name)
          << row(",%.9g,%.9g,%.9g,%.9g,%.6f,%.6f,%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                 model.patch_area[i], c.x, c.y, c.z, n.x, n.y, n.z, h.r, h.g, h.b, h.luminance(),
                 b.r, b.g, b.b, b.luminance() / kPi);
    }
  });
}

void write_sensor_csv(const std::filesystem::path& path, const Model& model, const Evaluation& e) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "sensor,x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lx\n";
    for (std::size_t s = 0; s < model.sensors.size(); ++s) {
      const ModelSensor& m = model.sensors[s];
      const Rgb& h = e.sensor_irradiance[s];
      out << csv_field(m.name)
          << row(",%.9g,%.9g,%.9g,%.6f,%.6f,%.6f,%.9g,%.9g,%.9g,%.9g\n", m.position.x, m.position.y,
                 m.position.z, m.normal.x, m.normal.y, m.normal.z, h.r, h.g, h.b, h.luminance());
    }
  });
}

void write_grid_csv(const std::filesystem::path& path, const std::vector<GridStats>& grids) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "grid,columns,rows,points,E_mean_lx,E_min_lx,E_max_lx,U0,target_lx,"
           "points_at_target_pct,area_at_target_pct,DF_mean_pct,DF_median_pct\n";
    for (const GridStats& g : grids) {
      out << csv_field(g.name)
          << row(",%d,%d,%d,%.9g,%.9g,%.9g,%.6f,%.9g,%.6g,%.6g,", g.columns, g.rows,
                 g.columns * g.rows, g.mean_lx, g.min_lx, g.max_lx, g.uniformity, g.target_lx,
                 100 * g.points_at_target, 100 * g.area_at_target);
      if (g.df_mean_pct)
        out << row("%.9g,%.9g", *g.df_mean_pct, *g.df_median_pct);
      else
        out << ',';
      out << '\n';
    }
  });
}

void write_outputs(const Model& model, const Evaluation& e, const std::filesystem::path& patch_csv,
                   const std::filesystem::path& sensor_csv, std::ostream& out) {
  if (!patch_csv.empty()) write_patch_csv(patch_csv, model, e);
  if (!sensor_csv.empty()) write_sensor_csv(sensor_csv, model, e);
  for (std::size_t s = 0; s < model.sensors.size(); ++s)
    out << "sensor " << model.sensors[s].name << ": " << e.sensor_irradiance[s].luminance()
        << " lx\n";
}

}  // namespace ca
