#include "precompute/pathtrace/request.h"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "common/base/error.h"
#include "common/base/flag_values.h"
#include "common/file/hdr_image.h"
#include "precompute/pathtrace/camera.h"
#include "precompute/pathtrace/environment.h"
#include "precompute/pathtrace/integrator.h"
#include "precompute/pathtrace/render.h"
#include "precompute/pathtrace/tables.h"
#include "precompute/pathtrace/tracer_scene.h"

namespace ca::pathtrace {

void PathTraceRequest::add_flags(CLI::App& app) {
  app.add_option("scene", scene_file, "scene.json")->required();
  eval.add_flags(app);
  app.add_option("--sensors", sensors_csv, "write the scene's sensors' illuminance (CSV)");
  app.add_option("--probes", probes_csv, "surface points name,x,y,z,nx,ny,nz (CSV)");
  app.add_option("--probe-out", probe_out, "write the probes' luminance (CSV)");
  app.add_option("--image", image, "write a linear radiance image, .hdr or .exr");
  app.add_option("--view", view,
                 "perspective | elevation-north | elevation-east | elevation-south | "
                 "elevation-west | plan")
      ->capture_default_str();
  app.add_option("--camera", camera, "perspective eye X,Y,Z (world: x east, y north, z up, m)");
  app.add_option("--target", target, "perspective target X,Y,Z");
  app.add_option("--fov", fov_y_deg, "perspective vertical field of view, degrees")
      ->capture_default_str();
  app.add_option("--size", size, "image size WxH")->capture_default_str();
  app.add_option("--target-error", target_error,
                 "relative standard error to reach at every sensor and probe")
      ->capture_default_str();
  app.add_option("--samples", samples,
                 "fixed samples per sensor and probe (instead of "
                 "--target-error)");
  app.add_option("--pixel-samples", pixel_samples, "samples per image pixel")
      ->capture_default_str();
  app.add_option("--seed", seed, "random seed; the result depends on it, not on --threads")
      ->capture_default_str();
  app.add_option("--threads", threads, "threads (0: all cores)")->capture_default_str();
  app.add_flag("--quiet", quiet, "no progress lines");
}

void PathTraceRequest::check() const {
  if (eval.no_tail) throw InputError("--no-tail: ca-pathtrace has no tail closure to switch off");
  if (!(target_error > 0 && target_error < 1))
    throw InputError("--target-error: must lie in (0, 1) (0.01 is 1 %)");
  if (samples && *samples == 0) throw InputError("--samples: must be at least 1");
  if (pixel_samples < 1) throw InputError("--pixel-samples: must be at least 1");
  if (threads < 0) throw InputError("--threads: must be ≥ 0");
  if (probes_csv.empty() != probe_out.empty())
    throw InputError(probes_csv.empty() ? "--probe-out needs --probes"
                                        : "--probes needs --probe-out");
  if (!image.empty()) hdr_format_of(image, "--image");
  if (sensors_csv.empty() && probes_csv.empty() && image.empty())
    throw InputError("nothing to do: give --sensors, --probes with --probe-out, or --image");
}

Model flag_model(const Scene& scene) {
  Model m;
  m.scene_file = scene.scene_file.string();
  m.site = scene.site;
  m.ground_reflectance = scene.ground_reflectance;
  for (const Material& mat : scene.materials) {
    ModelMaterial mm;
    mm.name = mat.name;
    mm.kind = mat.kind;
    mm.editable = true;
    mm.reflectance = mat.reflectance;
    mm.transmittance = mat.transmittance;
    mm.exitance = mat.exitance;
    mm.reflectance_variable = 0;  // any value: every material may be edited
    mm.transmittance_variable = mat.kind == MaterialKind::Glazing ? 0 : -1;
    m.materials.push_back(mm);
  }
  return m;
}

namespace {

// What the tracer models differently from the scene file, said out loud (never silently).
void warn_about_scene(const Scene& scene, std::ostream* log) {
  if (log == nullptr) return;
  for (const Material& m : scene.materials)
    if (m.kind == MaterialKind::Glazing && m.reflectance.max_component() > 0)
      *log << "ca-pathtrace: " << m.defined_at.str() << ": glazing \"" << m.name
           << "\" has a reflectance; like the precompute, the tracer models panes as pure "
              "transmission τ and reflects nothing off them\n";
}

std::vector<PointEstimate> sensor_pass(const PathTraceRequest& r, const Scene& scene,
                                       const Integrator& integrator,
                                       const EstimateSettings& settings, std::ostream& out,
                                       std::ostream* log) {
  if (scene.sensors.empty())
    throw InputError(FileLoc{scene.scene_file.string(), 0}, "--sensors: the scene has no sensors");
  std::vector<PointEstimate> e = estimate_sensors(integrator, scene.sensors, settings, log);
  for (std::size_t i = 0; i < e.size(); ++i) {
    char buf[200];
    std::snprintf(buf, sizeof buf, ": %.6g lx ± %.3g (%.2f %%, %llu samples)\n",
                  e[i].mean.luminance(), e[i].stderr_luminance, 100 * e[i].relative_error(),
                  static_cast<unsigned long long>(e[i].samples));
    out << "sensor " << scene.sensors[i].name << buf;
  }
  if (!r.sensors_csv.empty()) write_sensor_table(r.sensors_csv, scene.sensors, e);
  return e;
}

void probe_pass(const PathTraceRequest& r, const Scene& scene, const TracerScene& tracer,
                const Integrator& integrator, const EstimateSettings& settings, std::ostream* log) {
  const std::vector<Probe> probes = read_probes(r.probes_csv);
  std::vector<std::uint32_t> triangles;
  std::vector<std::string> materials;
  for (const Probe& p : probes) {
    triangles.push_back(probe_triangle(tracer, scene, p, r.probes_csv));
    materials.push_back(scene.materials[tracer.material(triangles.back()).value].name);
  }
  const std::vector<PointEstimate> e =
      estimate_probes(integrator, probes, triangles, settings, log);
  write_probe_table(r.probe_out, probes, materials, e);
}

void image_pass(const PathTraceRequest& r, const Scene& scene, const Integrator& integrator,
                std::ostream* log) {
  ViewSpec view;
  view.kind = r.view;
  view.fov_y_deg = r.fov_y_deg;
  if (!r.camera.empty()) view.eye = parse_point(r.camera, "--camera");
  if (!r.target.empty()) view.target = parse_point(r.target, "--target");
  ImageSettings s;
  parse_size(r.size, &s.width, &s.height);
  s.samples_per_pixel = r.pixel_samples;
  s.seed = r.seed;
  s.threads = r.threads;
  const PinholeCamera camera(scene, view, s.width, s.height);
  write_hdr_image(render_image(integrator, camera, s, log), r.image, "--image");
}

}  // namespace

void run_pathtrace(const PathTraceRequest& r, std::ostream& out, std::ostream* log) {
  r.check();
  const auto t0 = std::chrono::steady_clock::now();
  const Scene scene = load_scene(r.scene_file);
  const Model flags = flag_model(scene);
  const MaterialState state = r.eval.material_state(flags);
  const Daylight daylight = r.eval.daylight(flags);
  warn_about_scene(scene, log);
  if (log != nullptr) *log << "ca-pathtrace: " << describe(daylight) << "\n";

  const TracerScene tracer(scene, r.threads);
  const Environment environment(daylight, state.ground_reflectance);
  const Integrator integrator(tracer, SurfaceMaterials::from(scene, state), environment,
                              point_sources(scene));
  EstimateSettings settings;
  settings.seed = r.seed;
  settings.samples = r.samples;
  settings.target_error = r.target_error;
  settings.threads = r.threads;
  std::ostream* progress = r.quiet ? nullptr : log;
  if (!r.sensors_csv.empty()) sensor_pass(r, scene, integrator, settings, out, progress);
  if (!r.probes_csv.empty()) probe_pass(r, scene, tracer, integrator, settings, progress);
  if (!r.image.empty()) image_pass(r, scene, integrator, progress);
  if (log != nullptr) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    char buf[80];
    std::snprintf(buf, sizeof buf, "ca-pathtrace: done in %.1f s\n", s);
    *log << buf;
  }
}

}  // namespace ca::pathtrace
