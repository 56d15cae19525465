#include "common/base/tool_main.h"

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <functional>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/base/error.h"

namespace ca {
namespace {

// One run of a tool with a --level flag and a body; what it printed and returned.
struct Outcome {
  int code = -1;
  std::string out, err;
};

Outcome run_tool(std::vector<std::string> args, const std::function<int()>& body) {
  CLI::App app{"a test tool"};
  int level = 0;
  app.add_option("--level", level, "a number")->check(CLI::Range(0, 9));
  args.insert(args.begin(), "ca-test");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  Outcome o;
  o.code = tool_main("ca-test", app, static_cast<int>(argv.size()), argv.data(), body, out, err);
  o.out = out.str();
  o.err = err.str();
  return o;
}

int ok() { return kExitOk; }

TEST(ToolMain, HelpPrintsOnStdoutAndExitsZero) {
  const Outcome o = run_tool({"--help"}, [] { return kExitInternal; });
  EXPECT_EQ(o.code, 0);
  EXPECT_NE(o.out.find("--level"), std::string::npos) << o.out;
  EXPECT_EQ(o.err, "");
}

TEST(ToolMain, UnknownFlagExitsOneWithOneLine) {
  const Outcome o = run_tool({"--bogus"}, ok);
  EXPECT_EQ(o.code, 1);
  EXPECT_EQ(o.err.rfind("ca-test: ", 0), 0u) << o.err;
  EXPECT_NE(o.err.find("--bogus"), std::string::npos) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
}

TEST(ToolMain, FlagValueOutsideItsRangeExitsOne) {
  for (const char* value : {"10", "-1", "x"}) {
    const Outcome o = run_tool({"--level", value}, ok);
    EXPECT_EQ(o.code, 1) << value;
    EXPECT_NE(o.err.find("--level"), std::string::npos) << o.err;
  }
}

TEST(ToolMain, InputErrorExitsOneWithItsMessage) {
  const Outcome o = run_tool({"--level", "3"}, []() -> int {
    throw InputError(FileLoc{"scene.json", 7}, "reflectance 1.3 is above 1");
  });
  EXPECT_EQ(o.code, 1);
  EXPECT_EQ(o.err, "ca-test: scene.json:7: reflectance 1.3 is above 1\n");
}

TEST(ToolMain, BrokenCheckAndOtherExceptionsExitTwo) {
  const std::vector<std::function<int()>> bodies = {
      []() -> int {
        CA_CHECK_EQ(1, 2);
        return kExitOk;
      },
      []() -> int { throw std::bad_alloc(); },
      []() -> int { throw std::runtime_error("disk on fire"); },
      []() -> int { throw 42; },
  };
  for (const auto& body : bodies) {
    const Outcome o = run_tool({}, body);
    EXPECT_EQ(o.code, 2);
    EXPECT_EQ(o.err.rfind("ca-test: internal error: ", 0), 0u) << o.err;
  }
}

TEST(ToolMain, BodyCodeIsReturnedAndOnlyTheThreeCodesLeave) {
  EXPECT_EQ(run_tool({}, ok).code, 0);
  EXPECT_EQ(run_tool({}, [] { return kExitBadInput; }).code, 1);
  const Outcome o = run_tool({}, [] { return 106; });
  EXPECT_EQ(o.code, 2);  // a body returning anything else is a bug
  EXPECT_NE(o.err.find("internal error"), std::string::npos) << o.err;
}

}  // namespace
}  // namespace ca
