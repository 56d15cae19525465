#include "bench/viewer_truth_compare.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/base/error.h"

namespace ca {

namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const auto at = v.begin() + static_cast<std::ptrdiff_t>(q * double(v.size() - 1));
  std::nth_element(v.begin(), at, v.end());
  return *at;
}

// Lit floor pixels next to an unlit floor pixel (4-neighbours), as (x, y).
std::vector<std::pair<int, int>> edge(const std::vector<bool>& lit, const std::vector<bool>& floor,
                                      int width, int height) {
  std::vector<std::pair<int, int>> out;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::size_t i = std::size_t(y) * width + x;
      if (!floor[i] || !lit[i]) continue;
      // Within 2 pixels of the picture's border an edge along it cannot be placed.
      if (x < 2 || y < 2 || x >= width - 2 || y >= height - 2) continue;
      const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int u = x + dx[k], v = y + dy[k];
        if (u < 0 || v < 0 || u >= width || v >= height) continue;
        const std::size_t j = std::size_t(v) * width + u;
        if (floor[j] && !lit[j]) {
          out.push_back({x, y});
          break;
        }
      }
    }
  return out;
}

}  // namespace

LuminanceError luminance_error(const std::vector<double>& viewer, const std::vector<double>& truth,
                               const std::vector<PixelClass>& classes, PixelClass which) {
  CA_CHECK_EQ(viewer.size(), truth.size());
  CA_CHECK_EQ(viewer.size(), classes.size());
  std::vector<double> e;
  for (std::size_t i = 0; i < viewer.size(); ++i)
    if (classes[i] == which && truth[i] > 0) e.push_back(std::abs(viewer[i] - truth[i]) / truth[i]);
  LuminanceError out;
  out.pixels = e.size();
  out.median = quantile(e, 0.5);
  out.p95 = quantile(e, 0.95);
  return out;
}

EdgeOffset sun_patch_edge_offset(const std::vector<double>& viewer,
                                 const std::vector<double>& truth, const std::vector<bool>& floor,
                                 int width, int height) {
  const std::size_t n = std::size_t(width) * height;
  CA_CHECK_EQ(viewer.size(), n);
  CA_CHECK_EQ(truth.size(), n);
  CA_CHECK_EQ(floor.size(), n);
  EdgeOffset out;
  std::vector<double> on_floor;
  for (std::size_t i = 0; i < n; ++i)
    if (floor[i] && viewer[i] > 0) on_floor.push_back(viewer[i]);
  if (on_floor.empty()) return out;
  // Two classes in log luminance (isodata): the threshold midway between the mean logs of the
  // pixels below and above it, from the geometric mean of the 5th and 99th percentile.
  double t = 0.5 * (std::log(quantile(on_floor, 0.05)) + std::log(quantile(on_floor, 0.99)));
  for (int round = 0; round < 50; ++round) {
    double lo = 0, hi = 0;
    std::size_t nlo = 0, nhi = 0;
    for (double v : on_floor)
      if (std::log(v) > t) {
        hi += std::log(v);
        ++nhi;
      } else {
        lo += std::log(v);
        ++nlo;
      }
    if (nlo == 0 || nhi == 0) break;
    t = 0.5 * (lo / double(nlo) + hi / double(nhi));
  }
  out.threshold_cdm2 = std::exp(t);
  // The truth smoothed 3×3 over the floor.
  std::vector<double> smooth(n, 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::size_t i = std::size_t(y) * width + x;
      if (!floor[i]) continue;
      double sum = 0;
      int count = 0;
      for (int v = std::max(0, y - 1); v <= std::min(height - 1, y + 1); ++v)
        for (int u = std::max(0, x - 1); u <= std::min(width - 1, x + 1); ++u)
          if (floor[std::size_t(v) * width + u]) {
            sum += truth[std::size_t(v) * width + u];
            ++count;
          }
      smooth[i] = sum / count;
    }
  std::vector<bool> lit_viewer(n), lit_truth(n);
  for (std::size_t i = 0; i < n; ++i) {
    lit_viewer[i] = viewer[i] > out.threshold_cdm2;
    lit_truth[i] = smooth[i] > out.threshold_cdm2;
  }
  const auto a = edge(lit_viewer, floor, width, height), b = edge(lit_truth, floor, width, height);
  out.edge_pixels = a.size();
  if (a.empty()) return out;
  std::vector<double> d;
  for (const auto& [x, y] : a) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [u, v] : b) best = std::min(best, std::hypot(double(x - u), double(y - v)));
    d.push_back(best);
  }
  out.median = quantile(d, 0.5);
  out.p95 = quantile(d, 0.95);
  return out;
}

}  // namespace ca
