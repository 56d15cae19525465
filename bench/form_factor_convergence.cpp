// bench-form-factors: convergence of ray-cast form factors against closed-form values, and
// the time per patch. Prints a table; it passes or fails nothing.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "common/base/tool_main.h"
#include "precompute/form_factors.h"
#include "tests/precompute/patch_grid.h"

namespace {

using ca::test::add_rectangle;
using ca::test::PatchRange;

struct Case {
  const char* name;
  double reference;  // closed form, unit squares
  ca::PatchMesh mesh;
  PatchRange from, to;
};

Case parallel_squares(int cells) {
  Case c{"parallel, d = 1", 0.199825, {}, {}, {}};
  c.from = add_rectangle(c.mesh, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, cells, cells, ca::MaterialId(0));
  c.to = add_rectangle(c.mesh, {0, 0, 1}, {0, 1, 0}, {1, 0, 0}, cells, cells, ca::MaterialId(0));
  return c;
}

Case perpendicular_squares(int cells) {
  Case c{"perpendicular", 0.200044, {}, {}, {}};
  c.from = add_rectangle(c.mesh, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, cells, cells, ca::MaterialId(0));
  c.to = add_rectangle(c.mesh, {0, 0, 0}, {0, 1, 0}, {0, 0, 1}, cells, cells, ca::MaterialId(0));
  return c;
}

void run(const Case& c, const std::vector<int>& ray_counts, int threads, std::uint64_t seed) {
  const ca::RayDevice device;
  const ca::RayScene scene(device, c.mesh);
  std::printf("\n%s: %zu patches, F = %.6f, %d threads\n", c.name, c.mesh.size(), c.reference,
              ca::resolve_thread_count(threads));
  std::printf("%7s %10s %10s %12s %12s\n", "rays", "F", "rel.err", "us/patch", "Mrays/s");
  for (int n : ray_counts) {
    ca::FormFactorOptions options;
    options.rays_per_patch = n;
    options.threads = threads;
    options.seed = seed;
    const auto start = std::chrono::steady_clock::now();
    const auto rows = ca::compute_form_factors(scene, c.mesh, options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double f = ca::test::total_form_factor(c.mesh, rows, c.from, c.to);
    const double patches = static_cast<double>(c.mesh.size());
    std::printf("%7d %10.6f %10.2e %12.2f %12.2f\n", n, f, std::abs(f - c.reference) / c.reference,
                1e6 * seconds / patches, patches * n / seconds / 1e6);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Convergence and speed of ray-cast form factors on unit squares"};
  int cells = 10;
  int threads = 0;
  std::uint64_t seed = ca::FormFactorOptions{}.seed;
  std::vector<int> rays{16, 64, 256, 1024, 4096};
  app.add_option("--cells", cells, "Grid cells per square side (2 triangles each)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--threads", threads, "Threads (0: all hardware threads)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--rays", rays, "Rays per patch, one table row each")
      ->check(CLI::Range(1, 1 << 24));
  app.add_option("--seed", seed, "Sampling seed");
  return ca::tool_main("bench-form-factors", app, argc, argv, [&] {
    run(parallel_squares(cells), rays, threads, seed);
    run(perpendicular_squares(cells), rays, threads, seed);
    return ca::kExitOk;
  });
}
