#include "common/file/csv_output.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace ca {
namespace {

namespace fs = std::filesystem;

// Splits one CSV record per RFC 4180 (quoted fields, doubled quotes): the reading side.
std::vector<std::string> parse_record(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

TEST(CsvField, PlainTextStaysAsItIs) {
  EXPECT_EQ(csv_field("wall"), "wall");
  EXPECT_EQ(csv_field("glass (clear, 6 mm)"), "\"glass (clear, 6 mm)\"");
  EXPECT_EQ(csv_field(""), "");
}

TEST(CsvField, QuotesAreDoubledInsideQuotes) {
  EXPECT_EQ(csv_field("the \"blue\" wall"), "\"the \"\"blue\"\" wall\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
}

TEST(CsvField, EveryAwkwardNameReadsBackWhole) {
  for (const std::string name : {"a,b", "\"", ",\",", " leading", "trailing ", "x\"\"y", "ok"}) {
    const std::string line = "1," + csv_field(name) + ",2";
    const std::vector<std::string> fields = parse_record(line);
    ASSERT_EQ(fields.size(), 3u) << line;
    EXPECT_EQ(fields[1], name) << line;
  }
}

class CsvOutputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ca-csv-test-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::vector<std::vector<std::string>> records(const fs::path& p) const {
    std::ifstream in(p);
    std::vector<std::vector<std::string>> r;
    for (std::string line; std::getline(in, line);) r.push_back(parse_record(line));
    return r;
  }
  fs::path dir_;
};

TEST_F(CsvOutputTest, NamesWithCommasAndQuotesKeepTheColumns) {
  Model m;
  const std::vector<std::string> names = {"wall, north", "the \"jamb\"", "floor"};
  for (const std::string& n : names) {
    ModelMaterial mat;
    mat.name = n;
    m.materials.push_back(mat);
  }
  for (std::uint32_t p = 0; p < 3; ++p) {
    m.patch_area.push_back(0.5 + p);
    m.patch_material.push_back(p);
    m.patch_centroid.push_back(Vec3(p, 1, 2));
    m.patch_normal.push_back(Vec3(0, 0, 1));
  }
  m.sensors = {{"desk, \"left\"", {0.2, 0.3, 0.85}, {0, 0, 1}}};
  Evaluation e;
  e.patch_irradiance.assign(3, Rgb(1, 2, 3));
  e.patch_radiosity.assign(3, Rgb(0.5, 0.5, 0.5));
  e.sensor_irradiance = {Rgb(100, 100, 100)};
  std::ostringstream log;
  write_outputs(m, e, dir_ / "p.csv", dir_ / "s.csv", log);

  const auto patches = records(dir_ / "p.csv");
  ASSERT_EQ(patches.size(), 4u);
  for (std::size_t p = 0; p < 3; ++p) {
    ASSERT_EQ(patches[p + 1].size(), patches[0].size());
    EXPECT_EQ(patches[p + 1][1], names[p]);
  }
  const auto sensors = records(dir_ / "s.csv");
  ASSERT_EQ(sensors.size(), 2u);
  ASSERT_EQ(sensors[1].size(), sensors[0].size());
  EXPECT_EQ(sensors[1][0], "desk, \"left\"");
}

}  // namespace
}  // namespace ca
