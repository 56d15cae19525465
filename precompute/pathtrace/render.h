// The estimates ca-pathtrace writes: sensor illuminance, probe luminance, images.
#pragma once

#include <iosfwd>
#include <vector>

#include "common/file/hdr_image.h"
#include "common/scene/scene.h"
#include "precompute/pathtrace/camera.h"
#include "precompute/pathtrace/integrator.h"
#include "precompute/pathtrace/point_estimates.h"
#include "precompute/pathtrace/tables.h"

namespace ca::pathtrace {

// Illuminance (lx per channel) at each sensor, from its front hemisphere.
std::vector<PointEstimate> estimate_sensors(const Integrator& integrator,
                                            const std::vector<Sensor>& sensors,
                                            const EstimateSettings& settings, std::ostream* log);

// Luminance (cd/m² per channel) leaving each probe's surface (`triangles`: probe_triangle).
std::vector<PointEstimate> estimate_probes(const Integrator& integrator,
                                           const std::vector<Probe>& probes,
                                           const std::vector<std::uint32_t>& triangles,
                                           const EstimateSettings& settings, std::ostream* log);

struct ImageSettings {
  int width = 640, height = 400;
  int samples_per_pixel = 64;  // jittered over the pixel
  std::uint64_t seed = 1;
  int threads = 0;
};

// Radiance (cd/m² per channel) per pixel, averaged over the pixel's jittered samples.
HdrImage render_image(const Integrator& integrator, const PinholeCamera& camera,
                      const ImageSettings& settings, std::ostream* log);

}  // namespace ca::pathtrace
