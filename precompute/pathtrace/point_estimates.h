// Monte Carlo means at a set of points (sensors, probes) to a target relative standard error,
// or with a fixed sample count. Rounds: every point that has not reached its target draws
// more samples, as many as its error so far says it needs (at most 4× what it has). Sample k
// of point i always uses the stream (seed, kind, i, k), and partial sums are merged in a fixed
// order, so the results do not depend on the thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "common/base/types.h"
#include "precompute/pathtrace/sampler.h"

namespace ca::pathtrace {

struct EstimateSettings {
  std::uint64_t seed = 1;
  std::optional<std::uint64_t> samples;  // fixed count per point; else target_error
  double target_error = 0.01;            // relative standard error of the luminance Y
  std::uint64_t min_samples = 256;       // first round (and least count) under target_error
  std::uint64_t max_samples = std::uint64_t{1} << 24;  // a point stops here, target or not
  int threads = 0;                                     // 0: all hardware threads
};

struct PointEstimate {
  Rgb mean;
  double stderr_luminance = 0;  // standard error of mean.luminance()
  std::uint64_t samples = 0;
  // stderr / mean of the luminance; 0 where both are 0.
  double relative_error() const;
};

using PointSample = std::function<Rgb(std::size_t point, Sampler& sampler)>;

// `stage` names the work in the progress lines on `progress` (null: quiet).
std::vector<PointEstimate> estimate_points(std::size_t count, StreamKind kind,
                                           const PointSample& sample,
                                           const EstimateSettings& settings,
                                           const std::string& stage, std::ostream* progress);

}  // namespace ca::pathtrace
