// Progress of a long stage on stderr: stage name, percentage, rate and time left.
#pragma once

#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <string>

namespace ca {

class Progress {
 public:
  // `total` units of work (patches, rays, terms); `unit` names them in the rate ("patches/s").
  // `out` may be null: then nothing is printed (ranks other than 0, quiet runs).
  Progress(std::string stage, std::int64_t total, std::string unit, std::ostream* out);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Sets the amount done so far; prints at most a few times per second.
  void update(std::int64_t done);
  // Prints the final line with the elapsed time.
  void finish();
  double elapsed_seconds() const;

  // One status line, e.g. "form factors  42.0 %  1200 patches/s  12 s left".
  static std::string format_line(const std::string& stage, std::int64_t done, std::int64_t total,
                                 const std::string& unit, double elapsed_s);

 private:
  using Clock = std::chrono::steady_clock;
  std::string stage_;
  std::int64_t total_;
  std::string unit_;
  std::ostream* out_;
  Clock::time_point start_;
  Clock::time_point last_print_;
  std::int64_t done_ = 0;
  bool finished_ = false;
};

}  // namespace ca
