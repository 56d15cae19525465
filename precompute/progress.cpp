#include "precompute/progress.h"

#include <algorithm>
#include <cstdio>
#include <ostream>

namespace ca {

namespace {
std::string format_duration(double seconds) {
  char buf[32];
  if (seconds < 60) {
    std::snprintf(buf, sizeof buf, "%.0f s", seconds);
  } else if (seconds < 3600) {
    std::snprintf(buf, sizeof buf, "%d min %02d s", static_cast<int>(seconds / 60),
                  static_cast<int>(seconds) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%d h %02d min", static_cast<int>(seconds / 3600),
                  static_cast<int>(seconds / 60) % 60);
  }
  return buf;
}
}  // namespace

Progress::Progress(std::string stage, std::int64_t total, std::string unit, std::ostream* out)
    : stage_(std::move(stage)),
      total_(std::max<std::int64_t>(total, 0)),
      unit_(std::move(unit)),
      out_(out),
      start_(Clock::now()),
      last_print_(start_) {}

Progress::~Progress() {
  if (!finished_ && out_ && done_ > 0) *out_ << '\n';
}

double Progress::elapsed_seconds() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

std::string Progress::format_line(const std::string& stage, std::int64_t done, std::int64_t total,
                                  const std::string& unit, double elapsed_s) {
  const double fraction = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  const double rate = elapsed_s > 0 ? static_cast<double>(done) / elapsed_s : 0.0;
  char buf[160];
  if (done >= total) {
    std::snprintf(buf, sizeof buf, "%-16s 100.0 %%  %.0f %s/s  done in %s", stage.c_str(), rate,
                  unit.c_str(), format_duration(elapsed_s).c_str());
  } else {
    const double left = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
    std::snprintf(buf, sizeof buf, "%-16s %5.1f %%  %.0f %s/s  %s left", stage.c_str(),
                  100.0 * fraction, rate, unit.c_str(),
                  rate > 0 ? format_duration(left).c_str() : "?");
  }
  return buf;
}

void Progress::update(std::int64_t done) {
  done_ = std::min(done, total_);
  if (!out_) return;
  const auto now = Clock::now();
  if (now - last_print_ < std::chrono::milliseconds(250)) return;
  last_print_ = now;
  *out_ << '\r' << format_line(stage_, done_, total_, unit_, elapsed_seconds()) << std::flush;
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  done_ = total_;
  if (out_) *out_ << '\r' << format_line(stage_, done_, total_, unit_, elapsed_seconds()) << '\n';
}

}  // namespace ca
