#include "common/colour/icc.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/base/error.h"
#include "common/colour/colour.h"

namespace ca {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed afterwards.
class IccFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("ca_icc_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::vector<std::uint8_t>& bytes) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    return p;
  }

  fs::path dir_;
};

std::vector<Rgb> colour_grid(int steps) {
  std::vector<Rgb> grid;
  for (int r = 0; r <= steps; ++r)
    for (int g = 0; g <= steps; ++g)
      for (int b = 0; b <= steps; ++b)
        grid.emplace_back(double(r) / steps, double(g) / steps, double(b) / steps);
  return grid;
}

// Largest per-channel difference between an sRGB-profile transform and srgb_encode.
double max_difference_from_srgb_encode(const IccTransform& t, const std::vector<Rgb>& grid) {
  std::vector<double> out(grid.size() * 3);
  t.apply(grid, out);
  double worst = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const Rgb e = srgb_encode(grid[i]);
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(out[3 * i + c] - e[c]));
  }
  return worst;
}

TEST(Icc, BuiltInSrgbAgreesWithSrgbEncode) {
  const IccTransform t = IccTransform::from_linear_srgb(IccProfile::srgb());
  EXPECT_EQ(t.channels(), 3);
  const double worst = max_difference_from_srgb_encode(t, colour_grid(16));
  RecordProperty("max_abs_difference", std::to_string(worst));
  std::printf("lcms built-in sRGB vs srgb_encode, 17^3 grid: max |diff| = %.3g\n", worst);
  EXPECT_LT(worst, 1e-3);
}

TEST(Icc, BatchAndSingleApplyAgree) {
  const IccTransform t = IccTransform::from_linear_srgb(IccProfile::srgb());
  const std::vector<Rgb> in{{0.1, 0.5, 0.9}, {1, 0, 0}, {0.02, 0.02, 0.02}};
  std::vector<double> out(in.size() * 3);
  t.apply(in, out);
  for (std::size_t i = 0; i < in.size(); ++i) {
    const std::vector<double> one = t.apply(in[i]);
    ASSERT_EQ(one.size(), 3u);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(one[c], out[3 * i + c]);
  }
}

TEST(Icc, BatchApplyChecksOutputSize) {
  const IccTransform t = IccTransform::from_linear_srgb(IccProfile::srgb());
  const std::vector<Rgb> in(2);
  std::vector<double> out(5);
  EXPECT_THROW(t.apply(in, out), InternalError);
}

TEST(Icc, BuiltInSrgbDescribesItself) {
  const IccProfile p = IccProfile::srgb();
  EXPECT_EQ(p.device_space(), DeviceSpace::kRgb);
  EXPECT_NE(p.description().find("sRGB"), std::string::npos) << p.description();
}

TEST_F(IccFiles, ProfileFileRoundTripsAndStillEncodesSrgb) {
  const fs::path file = write("srgb.icc", IccProfile::srgb().bytes());
  const IccProfile p = IccProfile::from_file(file);
  EXPECT_EQ(p.name(), file.string());
  // The file stores the matrix in s15.16 fixed point, hence the looser bound.
  const IccTransform t = IccTransform::from_linear_srgb(p, RenderingIntent::kPerceptual);
  EXPECT_LT(max_difference_from_srgb_encode(t, colour_grid(8)), 1e-3);
}

TEST_F(IccFiles, MissingFileIsNamed) {
  const fs::path file = dir_ / "absent.icc";
  try {
    IccProfile::from_file(file);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("no such file"), std::string::npos) << msg;
  }
}

TEST_F(IccFiles, CorruptFileIsNamedWithLcmsReason) {
  std::vector<std::uint8_t> bytes(200, 0x41);  // "AAAA...": no ICC header
  const fs::path file = write("corrupt.icc", bytes);
  try {
    IccProfile::from_file(file);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(file.string() + ": not a valid ICC profile: ", 0), 0u) << msg;
    // Something from lcms after the colon, not just our prefix.
    EXPECT_GT(msg.size(), file.string().size() + 30) << msg;
  }
}

TEST_F(IccFiles, TruncatedProfileFailsWithNamedError) {
  std::vector<std::uint8_t> bytes = IccProfile::srgb().bytes();
  bytes.resize(bytes.size() / 3);
  const fs::path file = write("truncated.icc", bytes);
  // lcms may accept the header and tag table and fail only when it reads the tags.
  try {
    IccTransform::from_linear_srgb(IccProfile::from_file(file));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ca
