#include "common/file/hdr_image.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "common/base/error.h"
#include "tests/input_error_message.h"

namespace ca {
namespace {

std::filesystem::path out_dir() {
  const std::filesystem::path d =
      std::filesystem::path(CA_BINARY_DIR) / "test-output" / "hdr-image";
  std::filesystem::create_directories(d);
  return d;
}

HdrImage gradient(int w, int h) {
  HdrImage image{w, h, std::vector<float>(3 * std::size_t(w) * h)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        image.rgb[3 * (std::size_t(y) * w + x) + c] =
            float(std::pow(10.0, -2 + 0.3 * x + 0.5 * y) * (1 + 0.2 * c));
  return image;
}

TEST(Rgbe, PixelRoundTripKeepsOnePartIn128) {
  for (double v : {1e-6, 0.01, 0.5, 1.0, 3.7, 179.0, 6.5e4, 2e9}) {
    const float in[3] = {float(v), float(0.3 * v), float(0.02 * v)};
    unsigned char e[4];
    rgbe_from_float(in, e);
    float out[3];
    float_from_rgbe(e, out);
    EXPECT_NEAR(out[0], in[0], in[0] / 128) << v;
    EXPECT_NEAR(out[1], in[1], in[0] / 128) << v;  // the shared exponent is the largest channel's
    EXPECT_NEAR(out[2], in[2], in[0] / 128) << v;
  }
  const float zero[3] = {0, 0, 0};
  unsigned char e[4];
  rgbe_from_float(zero, e);
  EXPECT_EQ(e[3], 0);
}

TEST(Rgbe, FileRoundTripKeepsSizeOrientationAndValues) {
  for (const auto& [w, h] : {std::pair{7, 3}, std::pair{16, 9}}) {
    const HdrImage image = gradient(w, h);
    const std::filesystem::path p = out_dir() / ("gradient-" + std::to_string(w) + ".hdr");
    write_hdr_image(image, p, "--hdr");
    const HdrImage back = read_rgbe(p);
    ASSERT_EQ(back.width, w);
    ASSERT_EQ(back.height, h);
    for (std::size_t i = 0; i < image.rgb.size(); ++i)
      EXPECT_NEAR(back.rgb[i], image.rgb[i], image.rgb[i] / 60) << i;
    std::ifstream in(p);
    std::string first;
    std::getline(in, first);
    EXPECT_EQ(first, "#?RADIANCE");
  }
}

TEST(HdrImage, ExrIsWritten) {
  const std::filesystem::path p = out_dir() / "gradient.exr";
  std::filesystem::remove(p);
  write_hdr_image(gradient(8, 4), p, "--hdr");
  std::ifstream in(p, std::ios::binary);
  unsigned char magic[4] = {};
  in.read(reinterpret_cast<char*>(magic), 4);
  EXPECT_EQ(magic[0], 0x76);  // OpenEXR magic number 20000630
  EXPECT_EQ(magic[1], 0x2f);
  EXPECT_EQ(magic[2], 0x31);
  EXPECT_EQ(magic[3], 0x01);
}

TEST(HdrImage, BadPathsAreClearErrorsAndLeaveNoFile) {
  const std::filesystem::path missing = out_dir() / "no-such-folder" / "x.hdr";
  EXPECT_NE(
      test::message_of([&] { write_hdr_image(gradient(4, 4), missing, "--hdr"); }).find("--hdr: "),
      std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(missing.parent_path()));
  const std::filesystem::path exr = out_dir() / "no-such-folder" / "x.exr";
  EXPECT_NE(test::message_of([&] {
              write_hdr_image(gradient(4, 4), exr, "--hdr");
            }).find("--hdr: cannot write"),
            std::string::npos);
  EXPECT_NE(
      test::message_of([&] { hdr_format_of("view.png", "--hdr"); }).find("should end in .hdr"),
      std::string::npos);
}

}  // namespace
}  // namespace ca
