#include "common/base/error.h"

#include <gtest/gtest.h>

#include "common/base/types.h"

namespace ca {
namespace {

TEST(InputError, MessageStartsWithFileAndLine) {
  InputError e(FileLoc{"scene.json", 12}, "material \"jamb\": reflectance 1.3 is above 1");
  EXPECT_STREQ(e.what(), "scene.json:12: material \"jamb\": reflectance 1.3 is above 1");
  EXPECT_EQ(e.loc().line, 12);
}

TEST(Check, FailurePrintsBothValues) {
  try {
    CA_CHECK_EQ(2 + 2, 5);
    FAIL() << "check did not throw";
  } catch (const InternalError& e) {
    EXPECT_NE(std::string(e.what()).find("4 vs 5"), std::string::npos) << e.what();
  }
}

TEST(Ids, DefaultIsInvalidAndDistinctFromZero) {
  PatchId none;
  EXPECT_FALSE(none.valid());
  EXPECT_TRUE(PatchId(0).valid());
  EXPECT_LT(PatchId(1), PatchId(2));
}

TEST(Rgb, LuminanceUsesRec709Weights) {
  EXPECT_DOUBLE_EQ(Rgb(1, 1, 1).luminance(), 1.0);
  EXPECT_DOUBLE_EQ(Rgb(0, 1, 0).luminance(), 0.7152);
}

}  // namespace
}  // namespace ca
