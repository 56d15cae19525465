#include "precompute/pathtrace/point_estimates.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <ostream>

#include "common/base/error.h"
#include "common/base/parallel.h"
#include "precompute/progress.h"

namespace ca::pathtrace {

namespace {

// Samples per work item: enough that claiming one costs nothing next to its paths.
constexpr std::uint64_t kChunk = 32;

struct Sums {
  double r = 0, g = 0, b = 0, y2 = 0;
  std::uint64_t n = 0;
  void add(const Sums& o) {
    r += o.r;
    g += o.g;
    b += o.b;
    y2 += o.y2;
    n += o.n;
  }
};

struct WorkItem {
  std::size_t point = 0;
  std::uint64_t first = 0, count = 0;
};

PointEstimate estimate_of(const Sums& s) {
  PointEstimate e;
  e.samples = s.n;
  if (s.n == 0) return e;
  const double n = static_cast<double>(s.n);
  e.mean = Rgb(s.r, s.g, s.b) / n;
  const double y = e.mean.luminance();
  const double variance = s.n > 1 ? std::max(0.0, (s.y2 - n * y * y) / (n - 1)) : 0.0;
  e.stderr_luminance = std::sqrt(variance / n);
  return e;
}

std::uint64_t round_up(std::uint64_t n) { return (n + kChunk - 1) / kChunk * kChunk; }

// Samples point `e` still needs for the target (0: done).
std::uint64_t still_needed(const PointEstimate& e, const EstimateSettings& s) {
  if (s.samples) return *s.samples > e.samples ? *s.samples - e.samples : 0;
  if (e.samples >= s.max_samples) return 0;
  if (e.samples < s.min_samples) return s.min_samples - e.samples;
  const double rel = e.relative_error();
  if (rel <= s.target_error) return 0;
  const double n = static_cast<double>(e.samples);
  const double wanted = 1.1 * n * (rel / s.target_error) * (rel / s.target_error);
  const double more = std::clamp(wanted - n, static_cast<double>(kChunk), 4 * n);
  return std::min(round_up(static_cast<std::uint64_t>(more)), s.max_samples - e.samples);
}

}  // namespace

double PointEstimate::relative_error() const {
  const double y = mean.luminance();
  if (y > 0) return stderr_luminance / y;
  return stderr_luminance > 0 ? std::numeric_limits<double>::infinity() : 0.0;
}

std::vector<PointEstimate> estimate_points(std::size_t count, StreamKind kind,
                                           const PointSample& sample,
                                           const EstimateSettings& settings,
                                           const std::string& stage, std::ostream* progress) {
  CA_CHECK(settings.target_error > 0);
  std::vector<Sums> sums(count);
  std::vector<PointEstimate> estimates(count);
  for (int round = 0;; ++round) {
    std::vector<WorkItem> items;
    std::uint64_t total = 0;
    double worst = 0;
    for (std::size_t i = 0; i < count; ++i) {
      if (estimates[i].samples > 0) worst = std::max(worst, estimates[i].relative_error());
      const std::uint64_t need = still_needed(estimates[i], settings);
      for (std::uint64_t k = 0; k < need; k += kChunk)
        items.push_back({i, sums[i].n + k, std::min(kChunk, need - k)});
      total += need;
    }
    if (items.empty()) break;
    char title[160];
    if (round == 0 || settings.samples)
      std::snprintf(title, sizeof title, "%s, round %d", stage.c_str(), round + 1);
    else
      std::snprintf(title, sizeof title, "%s, round %d, worst error %.2f %% (target %.2f %%)",
                    stage.c_str(), round + 1, 100 * worst, 100 * settings.target_error);
    Progress bar(title, static_cast<std::int64_t>(total), "samples", progress);
    std::vector<Sums> partial(items.size());
    std::atomic<std::int64_t> done{0};
    std::mutex progress_mutex;  // Progress is not thread-safe
    parallel_for(items.size(), settings.threads, 1, [&](std::size_t begin, std::size_t end) {
      for (std::size_t w = begin; w < end; ++w) {
        const WorkItem& item = items[w];
        Sums s;
        for (std::uint64_t k = item.first; k < item.first + item.count; ++k) {
          Sampler sampler(settings.seed, kind, item.point, k);
          const Rgb v = sample(item.point, sampler);
          const double y = v.luminance();
          s.r += v.r;
          s.g += v.g;
          s.b += v.b;
          s.y2 += y * y;
          ++s.n;
        }
        partial[w] = s;
        const std::int64_t so_far = done += static_cast<std::int64_t>(item.count);
        const std::lock_guard<std::mutex> lock(progress_mutex);
        bar.update(so_far);
      }
    });
    bar.finish();
    for (std::size_t w = 0; w < items.size(); ++w) sums[items[w].point].add(partial[w]);
    for (std::size_t i = 0; i < count; ++i) estimates[i] = estimate_of(sums[i]);
  }
  return estimates;
}

}  // namespace ca::pathtrace
