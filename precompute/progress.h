// Progress of a long stage on stderr: stage name, percentage, rate and time left. On a
// terminal one line is rewritten in place (`\r`) a few times a second; to a file or a pipe (a
// Slurm log, `2> log`) each report is a plain line of its own, once per interval.
#pragma once

#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <string>

namespace ca {

enum class ProgressStyle {
  Terminal,  // "\r" + line, rewritten in place; a newline when the stage ends
  Plain,     // line + "\n", one per interval
};

// Terminal when `out` is std::cerr/std::clog on a terminal stderr (or std::cout on a terminal
// stdout), else Plain (files, pipes, string streams).
ProgressStyle progress_style_for(const std::ostream* out);

struct ProgressOptions {
  ProgressStyle style = ProgressStyle::Plain;
  std::chrono::milliseconds interval{250};
  // What the style and interval are for `out`: 250 ms on a terminal, 10 s to a log.
  static ProgressOptions for_stream(const std::ostream* out);
};

class Progress {
 public:
  // `total` units of work (patches, rays, terms); `unit` names them in the rate ("patches/s").
  // `out` may be null: then nothing is printed (ranks other than 0, quiet runs). The style
  // and interval follow `out` (ProgressOptions::for_stream) unless given.
  Progress(std::string stage, std::int64_t total, std::string unit, std::ostream* out);
  Progress(std::string stage, std::int64_t total, std::string unit, std::ostream* out,
           const ProgressOptions& options);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Sets the amount done so far; prints at most once per interval.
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
  ProgressOptions options_;
  Clock::time_point start_;
  Clock::time_point last_print_;
  std::int64_t done_ = 0;
  bool finished_ = false;
  bool printed_ = false;  // a Terminal line is open (needs its newline)
};

}  // namespace ca
