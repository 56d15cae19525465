#include "precompute/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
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

ProgressStyle progress_style_for(const std::ostream* out) {
  int fd = -1;
  if (out == &std::cerr || out == &std::clog) fd = STDERR_FILENO;
  if (out == &std::cout) fd = STDOUT_FILENO;
  return fd >= 0 && ::isatty(fd) ? ProgressStyle::Terminal : ProgressStyle::Plain;
}

ProgressOptions ProgressOptions::for_stream(const std::ostream* out) {
  ProgressOptions o;
  o.style = progress_style_for(out);
  o.interval = o.style == ProgressStyle::Terminal ? std::chrono::milliseconds(250)
                                                  : std::chrono::milliseconds(10000);
  return o;
}

Progress::Progress(std::string stage, std::int64_t total, std::string unit, std::ostream* out)
    : Progress(std::move(stage), total, std::move(unit), out, ProgressOptions::for_stream(out)) {}

Progress::Progress(std::string stage, std::int64_t total, std::string unit, std::ostream* out,
                   const ProgressOptions& options)
    : stage_(std::move(stage)),
      total_(std::max<std::int64_t>(total, 0)),
      unit_(std::move(unit)),
      out_(out),
      options_(options),
      start_(Clock::now()),
      last_print_(start_) {}

Progress::~Progress() {
  if (!finished_ && out_ && printed_) *out_ << '\n';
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
  if (now - last_print_ < options_.interval) return;
  last_print_ = now;
  const std::string line = format_line(stage_, done_, total_, unit_, elapsed_seconds());
  if (options_.style == ProgressStyle::Terminal) {
    *out_ << '\r' << line << std::flush;
    printed_ = true;
  } else {
    *out_ << line << '\n' << std::flush;
  }
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  done_ = total_;
  if (!out_) return;
  if (options_.style == ProgressStyle::Terminal) *out_ << '\r';
  *out_ << format_line(stage_, done_, total_, unit_, elapsed_seconds()) << '\n' << std::flush;
  printed_ = false;
}

}  // namespace ca
