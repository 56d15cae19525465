#include "common/file/json_reader.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "common/file/json_locator.h"
#include "tests/input_error_message.h"

namespace ca {
namespace {

using test::message_of;

TEST(JsonLocator, MapsPointersToLinesOfKeysAndElements) {
  const std::string text =
      "{\n"
      "  \"a\": {\"b\": [1,\n"
      "     2, {\"c/d\": \"x\\\"{[,y\"}]},\n"
      "  \"e~\": true\n"
      "}\n";
  const JsonDocument doc("t.json", text);
  const JsonLocator& loc = doc.locator();
  EXPECT_EQ(loc.line(""), 1);
  EXPECT_EQ(loc.line("/a"), 2);
  EXPECT_EQ(loc.line("/a/b/0"), 2);
  EXPECT_EQ(loc.line("/a/b/1"), 3);
  EXPECT_EQ(loc.line("/a/b/2/c~1d"), 3);
  EXPECT_EQ(loc.line("/e~0"), 4);
  EXPECT_EQ(loc.line("/nothing"), 0);
  EXPECT_EQ(loc.line_or_parent("/a/b/7"), 2);
}

TEST(JsonLocator, TextPositionIsOneBased) {
  const TextPosition p = text_position("ab\ncd", 4);
  EXPECT_EQ(p.line, 2);
  EXPECT_EQ(p.column, 2);
}

TEST(JsonDocument, MalformedJsonGivesLineAndColumn) {
  const std::string m = message_of([] { JsonDocument("s.json", "{\n  \"a\": tru,\n}"); });
  EXPECT_NE(m.find("s.json:2: malformed JSON at column 11"), std::string::npos) << m;
}

// Found by the variant fuzz target (fuzz/crashes/variant): a NUL ended the parse early and the
// key locator then met text the parser never saw, and threw past the reader.
TEST(JsonDocument, NulByteIsMalformedJsonNotACrash) {
  for (const std::string& text :
       {std::string("40111\0\0{\"a\n\": 1}", 15), std::string("{\"a\": 1}\0", 9),
        std::string("{\"x\": \"y\0z\"}", 13)}) {
    const std::string m = message_of([&] { JsonDocument("v.json", text); });
    EXPECT_EQ(m.rfind("v.json:1: malformed JSON at column ", 0), 0u) << m;
    EXPECT_NE(m.find("NUL"), std::string::npos) << m;
  }
}

TEST(JsonDocument, DuplicateKeyIsAnError) {
  const std::string m = message_of([] { JsonDocument("s.json", "{\"a\": 1,\n \"a\": 2}"); });
  EXPECT_NE(m.find("s.json:2: field \"a\" appears twice (first at line 1)"), std::string::npos)
      << m;
}

TEST(JsonDocument, NumberOverflowNamesItsLine) {
  const std::string m = message_of([] { JsonDocument("s.json", "{\n\"a\":\n 1e999}"); });
  EXPECT_NE(m.find("s.json:3: malformed JSON"), std::string::npos) << m;
}

TEST(JsonNode, WrongTypeSaysWhatWasExpectedAndFound) {
  const JsonDocument doc("s.json", "{\n\"scale\": \"1.0\"}");
  const std::string m = message_of([&] { (void)doc.root().required("scale").number(); });
  EXPECT_EQ(m, "s.json:2: \"scale\" must be a number, got a string");
}

TEST(JsonNode, UnknownFieldSuggestsTheNearestKnownOne) {
  const JsonDocument doc("s.json", "{\"up\": \"y\",\n\"scael\": 2}");
  const std::string m = message_of([&] { doc.root().expect_fields({"up", "scale"}, "the scene"); });
  EXPECT_NE(m.find("s.json:2: unknown field \"scael\" in the scene (did you mean \"scale\"?)"),
            std::string::npos)
      << m;
}

TEST(DidYouMean, IgnoresFarNames) {
  EXPECT_EQ(did_you_mean("colour", {"hex", "rgb", "lab"}), "");
  EXPECT_EQ(did_you_mean("Wall", {"wall", "floor"}), " (did you mean \"wall\"?)");
}

}  // namespace
}  // namespace ca
