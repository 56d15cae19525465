// The script's parse step (viewer/script.h): every line is checked before any runs, and a bad
// one is an InputError naming the script and its line.
#include "viewer/script.h"

#include <gtest/gtest.h>

#include <string>

#include "common/base/error.h"

namespace ca {
namespace {

// The message of the InputError that parsing `text` gives ("" if none).
std::string parse_error(const std::string& text) {
  try {
    parse_script(text, "s.txt");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ScriptParse, KeepsEachCommandsLineAndLeavesOutBlankAndCommentLines) {
  const auto commands = parse_script(
      "# a comment\n\nsize 32x24\n  material \"a wall\" #ff8800 # orange\nquit", "s.txt");
  ASSERT_EQ(commands.size(), 3u);
  EXPECT_EQ(commands[0].loc.str(), "s.txt:3");
  EXPECT_EQ(commands[1].loc.str(), "s.txt:4");
  EXPECT_EQ(commands[1].words, (std::vector<std::string>{"material", "a wall", "#ff8800"}));
  EXPECT_EQ(commands[2].loc.str(), "s.txt:5");
  EXPECT_FALSE(commands[0].uses_files);
}

TEST(ScriptParse, MarksTheCommandsThatNameFiles) {
  for (const char* line :
       {"screenshot a.png", "window-screenshot a.png", "variant-save v.json", "variant-load v.json",
        "compare v.json", "projector c.json o.png", "colour-card c.pdf"}) {
    const auto c = parse_script_line(line, {"s.txt", 1});
    ASSERT_TRUE(c) << line;
    EXPECT_TRUE(c->uses_files) << line;
  }
  EXPECT_FALSE(parse_script_line("   # nothing", {"s.txt", 1}));
}

TEST(ScriptParse, ABadLineAnywhereIsFoundBeforeAnythingRuns) {
  EXPECT_EQ(parse_error("size 32x24\nscreenshot a.png\nsky 16\n").rfind("s.txt:3: sky:", 0), 0u)
      << parse_error("size 32x24\nscreenshot a.png\nsky 16\n");
}

TEST(ScriptParse, EachKindOfBadArgumentNamesItsLine) {
  const std::pair<const char*, const char*> cases[] = {
      {"bogus 1", "unknown command \"bogus\""},
      {"material wall", "material: expected NAME"},
      {"material wall #ff88", "#ff88"},
      {"lab wall 200,0,0", "outside the sRGB gamut"},
      {"lrv wall 101", "0..100"},
      {"transmittance glass x", "\"x\" is not a number"},
      {"ground nan", "\"nan\" is not a number"},
      {"sky 2.5", "not a whole number"},
      {"sun 95,180", "sun"},
      {"date 2024-13-01", "2024-13-01"},
      {"time 25:00", "25:00"},
      {"site 91,0,1", "latitude"},
      {"view sideways", "sideways"},
      {"unfold 0", "rooms are numbered from 1"},
      {"camera 1,1,1 1,1,1", "the same point"},
      {"camera 1,1 0,0,0", "expected 3 comma-separated numbers"},
      {"exposure bright", "bright"},
      {"display filmic", "filmic"},
      {"false-colour heat", "heat"},
      {"shading glossy", "smooth or flat"},
      {"select -1 4", "lies outside the view"},
      {"size 8x8", "at least 16x16"},
      {"size 20000x20", "1..16384"},
      {"projector c.json o.png bogus=1", "unknown option \"bogus=1\""},
      {"projector c.json o.png ambient=x", "ambient"},
      {"colour-card c.pdf room=0", "rooms are numbered from 1"},
      {"print \"unterminated", "unterminated"},
  };
  for (const auto& [line, what] : cases) {
    const std::string message = parse_error(std::string("size 32x24\n") + line + "\n");
    EXPECT_EQ(message.rfind("s.txt:2: ", 0), 0u) << line << " → " << message;
    EXPECT_NE(message.find(what), std::string::npos) << line << " → " << message;
  }
}

}  // namespace
}  // namespace ca
