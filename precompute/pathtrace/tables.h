// The CSV tables of ca-pathtrace: probe points in, sensor and probe estimates out.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/scene/scene.h"
#include "precompute/pathtrace/point_estimates.h"
#include "precompute/pathtrace/tracer_scene.h"

namespace ca::pathtrace {

struct Probe {
  std::string name;
  Vec3 position;  // on a surface
  Vec3 normal;    // unit, the surface's front side
  int line = 0;   // in the probes file
};

// A header line "name,x,y,z,nx,ny,nz" (name optional: "x,y,z,nx,ny,nz", then probe-LINE),
// then one probe per line; blank lines and lines starting with # are skipped. InputError
// with file:line for anything else (a missing or non-numeric value, a zero normal).
std::vector<Probe> read_probes(const std::filesystem::path& path);

// The front-facing opaque triangle a probe lies on: the first one hit from 1 mm (or more,
// far from the origin) in front of it along −normal, within twice that. InputError with the
// probe's line when there is none, or when it is glazing.
std::uint32_t probe_triangle(const TracerScene& scene, const Scene& model, const Probe& probe,
                             const std::filesystem::path& file);

// sensor,x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lx,stderr_lx (ca-eval's columns + stderr).
void write_sensor_table(const std::filesystem::path& path, const std::vector<Sensor>& sensors,
                        const std::vector<PointEstimate>& estimates);
// probe,x,y,z,nx,ny,nz,material,L_r,L_g,L_b,luminance_cdm2,stderr_cdm2,samples.
void write_probe_table(const std::filesystem::path& path, const std::vector<Probe>& probes,
                       const std::vector<std::string>& materials,
                       const std::vector<PointEstimate>& estimates);

}  // namespace ca::pathtrace
