#include <gtest/gtest.h>

#include <sstream>

#include "precompute/progress.h"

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

}  // namespace
}  // namespace ca
