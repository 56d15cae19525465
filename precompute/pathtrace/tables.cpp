#include "precompute/pathtrace/tables.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <sstream>

#include "common/base/error.h"
#include "common/file/atomic_write.h"

namespace ca::pathtrace {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) {
    const auto a = cell.find_first_not_of(" \t\r");
    const auto b = cell.find_last_not_of(" \t\r");
    out.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
  }
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

double number(const std::string& text, const FileLoc& loc, const char* column) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw InputError(loc, std::string(column) + ": \"" + text + "\" is not a number");
}

std::string row(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string row(const char* format, ...) {
  char buf[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return buf;
}

}  // namespace

std::vector<Probe> read_probes(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open the probes file");
  std::string line;
  int line_no = 0;
  bool named = false, header = false;
  std::vector<Probe> probes;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[0] == '#') continue;
    const FileLoc loc{path.string(), line_no};
    const std::vector<std::string> cells = split(line);
    if (!header) {
      if (cells == std::vector<std::string>{"name", "x", "y", "z", "nx", "ny", "nz"}) {
        named = true;
      } else if (cells != std::vector<std::string>{"x", "y", "z", "nx", "ny", "nz"}) {
        throw InputError(loc, "expected the header \"name,x,y,z,nx,ny,nz\" or \"x,y,z,nx,ny,nz\"");
      }
      header = true;
      continue;
    }
    const std::size_t want = named ? 7 : 6;
    if (cells.size() != want)
      throw InputError(
          loc, "expected " + std::to_string(want) + " values, got " + std::to_string(cells.size()));
    Probe p;
    p.line = line_no;
    const std::size_t o = named ? 1 : 0;
    p.name = named ? cells[0] : "probe-" + std::to_string(line_no);
    if (p.name.empty()) throw InputError(loc, "name: empty");
    const char* columns[6] = {"x", "y", "z", "nx", "ny", "nz"};
    double v[6];
    for (std::size_t k = 0; k < 6; ++k) v[k] = number(cells[o + k], loc, columns[k]);
    p.position = Vec3(v[0], v[1], v[2]);
    const Vec3 n(v[3], v[4], v[5]);
    if (!(glm::length(n) > 1e-9)) throw InputError(loc, "the normal is zero");
    p.normal = glm::normalize(n);
    probes.push_back(p);
  }
  if (!header) throw InputError(path.string() + ": empty probes file (no header line)");
  return probes;
}

std::uint32_t probe_triangle(const TracerScene& scene, const Scene& model, const Probe& probe,
                             const std::filesystem::path& file) {
  const double delta = std::max(1e-3, 4 * scene.offset(probe.position));
  const TracerScene::Hit hit =
      scene.closest(probe.position + probe.normal * delta, -probe.normal, 2 * delta);
  const FileLoc loc{file.string(), probe.line};
  if (hit.escaped() || !hit.front)
    throw InputError(loc, "probe \"" + probe.name + "\": no surface facing its normal within " +
                              row("%.3g", 1000 * delta) + " mm of the point");
  const Material& m = model.materials[scene.material(hit.triangle).value];
  if (m.kind == MaterialKind::Glazing)
    throw InputError(loc, "probe \"" + probe.name + "\": lies on glazing \"" + m.name +
                              "\" (glazing has no luminance of its own)");
  return hit.triangle;
}

void write_sensor_table(const std::filesystem::path& path, const std::vector<Sensor>& sensors,
                        const std::vector<PointEstimate>& estimates) {
  CA_CHECK_EQ(sensors.size(), estimates.size());
  write_file_atomically(path, [&](std::ostream& out) {
    out << "sensor,x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lx,stderr_lx\n";
    for (std::size_t s = 0; s < sensors.size(); ++s) {
      const Sensor& m = sensors[s];
      const Rgb& h = estimates[s].mean;
      out << m.name
          << row(",%.9g,%.9g,%.9g,%.6f,%.6f,%.6f,%.9g,%.9g,%.9g,%.9g,%.6g\n", m.position.x,
                 m.position.y, m.position.z, m.normal.x, m.normal.y, m.normal.z, h.r, h.g, h.b,
                 h.luminance(), estimates[s].stderr_luminance);
    }
  });
}

void write_probe_table(const std::filesystem::path& path, const std::vector<Probe>& probes,
                       const std::vector<std::string>& materials,
                       const std::vector<PointEstimate>& estimates) {
  CA_CHECK_EQ(probes.size(), estimates.size());
  CA_CHECK_EQ(probes.size(), materials.size());
  write_file_atomically(path, [&](std::ostream& out) {
    out << "probe,x,y,z,nx,ny,nz,material,L_r,L_g,L_b,luminance_cdm2,stderr_cdm2,samples\n";
    for (std::size_t i = 0; i < probes.size(); ++i) {
      const Probe& p = probes[i];
      const Rgb& l = estimates[i].mean;
      out << p.name
          << row(",%.9g,%.9g,%.9g,%.6f,%.6f,%.6f,", p.position.x, p.position.y, p.position.z,
                 p.normal.x, p.normal.y, p.normal.z)
          << materials[i]
          << row(",%.9g,%.9g,%.9g,%.9g,%.6g,%llu\n", l.r, l.g, l.b, l.luminance(),
                 estimates[i].stderr_luminance,
                 static_cast<unsigned long long>(estimates[i].samples));
    }
  });
}

}  // namespace ca::pathtrace
