#include "precompute/pathtrace/render.h"

#include <mutex>

#include "common/base/error.h"
#include "common/base/parallel.h"
#include "precompute/progress.h"

namespace ca::pathtrace {

std::vector<PointEstimate> estimate_sensors(const Integrator& integrator,
                                            const std::vector<Sensor>& sensors,
                                            const EstimateSettings& settings, std::ostream* log) {
  return estimate_points(
      sensors.size(), StreamKind::Sensor,
      [&](std::size_t i, Sampler& s) {
        return integrator.irradiance(sensors[i].position, sensors[i].normal, s);
      },
      settings, "sensors", log);
}

std::vector<PointEstimate> estimate_probes(const Integrator& integrator,
                                           const std::vector<Probe>& probes,
                                           const std::vector<std::uint32_t>& triangles,
                                           const EstimateSettings& settings, std::ostream* log) {
  CA_CHECK_EQ(probes.size(), triangles.size());
  return estimate_points(
      probes.size(), StreamKind::Probe,
      [&](std::size_t i, Sampler& s) {
        return integrator.surface_luminance(triangles[i], probes[i].position, s);
      },
      settings, "probes", log);
}

HdrImage render_image(const Integrator& integrator, const PinholeCamera& camera,
                      const ImageSettings& settings, std::ostream* log) {
  CA_CHECK(settings.width > 0 && settings.height > 0 && settings.samples_per_pixel > 0);
  HdrImage image;
  image.width = settings.width;
  image.height = settings.height;
  image.rgb.resize(3 * static_cast<std::size_t>(image.width) * image.height);
  Progress bar("image", image.height, "rows", log);
  std::mutex progress_mutex;
  std::int64_t rows_done = 0;
  parallel_for(
      static_cast<std::size_t>(image.height), settings.threads, 1,
      [&](std::size_t begin, std::size_t end) {
        for (std::size_t y = begin; y < end; ++y) {
          for (int x = 0; x < image.width; ++x) {
            const std::size_t index =
                y * static_cast<std::size_t>(image.width) + static_cast<std::size_t>(x);
            Rgb sum;
            for (int k = 0; k < settings.samples_per_pixel; ++k) {
              Sampler s(settings.seed, StreamKind::Pixel, index, static_cast<std::uint64_t>(k));
              const Vec2 jitter = s.next2();
              const CameraRay r = camera.ray(x + jitter.x, static_cast<double>(y) + jitter.y);
              sum += integrator.camera_radiance(r.origin, r.direction, s);
            }
            const Rgb mean = sum / settings.samples_per_pixel;
            for (int c = 0; c < 3; ++c) image.rgb[3 * index + c] = static_cast<float>(mean[c]);
          }
          const std::lock_guard<std::mutex> lock(progress_mutex);
          bar.update(++rows_done);
        }
      });
  bar.finish();
  return image;
}

}  // namespace ca::pathtrace
