#include "precompute/progress.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>

namespace ca {
namespace {

TEST(Progress, LineShowsPercentRateAndTimeLeft) {
  const std::string line = Progress::format_line("form factors", 250, 1000, "patches", 5.0);
  EXPECT_NE(line.find("25.0 %"), std::string::npos) << line;
  EXPECT_NE(line.find("50 patches/s"), std::string::npos) << line;
  EXPECT_NE(line.find("15 s left"), std::string::npos) << line;
}

TEST(Progress, FinishedLineSaysDone) {
  std::ostringstream out;
  Progress p("visibility", 10, "patches", &out);
  p.update(10);
  p.finish();
  EXPECT_NE(out.str().find("100.0 %"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("done in"), std::string::npos) << out.str();
}

ProgressOptions every_update(ProgressStyle style) {
  ProgressOptions o;
  o.style = style;
  o.interval = std::chrono::milliseconds(0);
  return o;
}

std::size_t count(const std::string& text, char c) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), c));
}

TEST(Progress, ToALogEachReportIsAPlainLine) {
  for (const int steps : {1, 3, 17}) {
    std::ostringstream out;
    {
      Progress p("form factors", steps, "patches", &out, every_update(ProgressStyle::Plain));
      for (int i = 1; i <= steps; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        p.update(i);
      }
      p.finish();
    }
    const std::string text = out.str();
    EXPECT_EQ(count(text, '\r'), 0u) << text;
    EXPECT_EQ(count(text, '\n'), static_cast<std::size_t>(steps) + 1) << text;
    EXPECT_EQ(text.back(), '\n');
  }
}

TEST(Progress, OnATerminalTheLineIsRewrittenInPlace) {
  std::ostringstream out;
  {
    Progress p("visibility", 5, "patches", &out, every_update(ProgressStyle::Terminal));
    for (int i = 1; i <= 5; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      p.update(i);
    }
    p.finish();
  }
  const std::string text = out.str();
  EXPECT_EQ(count(text, '\r'), 6u) << text;
  EXPECT_EQ(count(text, '\n'), 1u) << text;
}

TEST(Progress, UnfinishedTerminalLineIsEndedAndPlainLinesAreNotRepeated) {
  std::ostringstream terminal, plain;
  {
    Progress t("exchange", 10, "terms", &terminal, every_update(ProgressStyle::Terminal));
    Progress p("exchange", 10, "terms", &plain, every_update(ProgressStyle::Plain));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    t.update(4);
    p.update(4);
  }  // destroyed without finish(), e.g. by an exception
  EXPECT_EQ(terminal.str().back(), '\n');
  EXPECT_EQ(count(plain.str(), '\n'), 1u) << plain.str();
}

TEST(Progress, ReportsAtMostOncePerInterval) {
  std::ostringstream out;
  ProgressOptions o;
  o.style = ProgressStyle::Plain;
  o.interval = std::chrono::hours(1);
  Progress p("rays", 1000, "rays", &out, o);
  for (int i = 0; i < 1000; ++i) p.update(i);
  EXPECT_EQ(out.str(), "");
  p.finish();
  EXPECT_EQ(count(out.str(), '\n'), 1u);
}

// stderr pointed at a file, then at a pseudo-terminal: the style follows it.
TEST(Progress, StyleFollowsWhereStderrGoes) {
  EXPECT_EQ(progress_style_for(nullptr), ProgressStyle::Plain);
  std::ostringstream s;
  EXPECT_EQ(progress_style_for(&s), ProgressStyle::Plain);
  std::cerr.flush();
  const int saved = ::dup(STDERR_FILENO);
  ASSERT_GE(saved, 0);
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  ::dup2(::fileno(file), STDERR_FILENO);
  EXPECT_EQ(progress_style_for(&std::cerr), ProgressStyle::Plain);
  EXPECT_EQ(ProgressOptions::for_stream(&std::cerr).interval, std::chrono::milliseconds(10000));
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master >= 0 && ::grantpt(master) == 0 && ::unlockpt(master) == 0) {
    const int tty = ::open(::ptsname(master), O_RDWR | O_NOCTTY);
    ASSERT_GE(tty, 0);
    ::dup2(tty, STDERR_FILENO);
    EXPECT_EQ(progress_style_for(&std::cerr), ProgressStyle::Terminal);
    EXPECT_EQ(progress_style_for(&std::clog), ProgressStyle::Terminal);
    ::close(tty);
  }
  ::dup2(saved, STDERR_FILENO);
  ::close(saved);
  if (master >= 0) ::close(master);
  std::fclose(file);
}

}  // namespace
}  // namespace ca
