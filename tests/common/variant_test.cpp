#include "common/evaluation/variant.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "common/base/error.h"
#include "common/light/sky_dome.h"
#include "tests/input_error_message.h"
#include "tests/temp_files.h"

namespace ca {
namespace {

Model two_material_model() {
  Model m;
  m.site = Site{50.98, 11.33, 1, 200};
  ModelMaterial wall;
  wall.name = "wall";
  wall.reflectance = Rgb(0.8, 0.8, 0.78);
  wall.reflectance_variable = 0;
  ModelMaterial facade;
  facade.name = "facade";
  facade.editable = false;
  facade.reflectance = Rgb(0.45, 0.42, 0.38);
  ModelMaterial glass;
  glass.name = "glass";
  glass.kind = MaterialKind::Glazing;
  glass.transmittance = 0.8;
  glass.transmittance_variable = 1;
  m.materials = {wall, facade, glass};
  return m;
}

std::string error_of(const std::string& text, const Model& m) {
  return test::message_of([&] { parse_variant("v.json", text, m); });
}

TEST(Variant, SavedAndLoadedIsTheSameDesign) {
  const Model m = two_material_model();
  DesignState s;
  s.name = "warm";
  s.materials = MaterialState::defaults(m);
  s.materials.reflectance[0] = Rgb(0.9, 0.4, 0.123456789012345);
  s.materials.transmittance[2] = 0.55;
  s.materials.ground_reflectance = 0.3;
  s.light.sky_type = 3;
  s.light.date = LocalDate{2026, 6, 21};
  s.light.time = LocalTime{15, 30, 0};
  s.light.site = m.site;
  s.light.sun_normal_lx = 65000;
  const DesignState back = parse_variant("v.json", variant_json_text(m, s), m);
  EXPECT_EQ(back.name, "warm");
  EXPECT_EQ(back.materials.reflectance, s.materials.reflectance);
  EXPECT_EQ(back.materials.transmittance, s.materials.transmittance);
  EXPECT_EQ(back.materials.ground_reflectance, 0.3);
  EXPECT_TRUE(back.light == s.light);
}

TEST(Variant, FixedSunPositionRoundTrips) {
  const Model m = two_material_model();
  DesignState s;
  s.materials = MaterialState::defaults(m);
  s.light.site = m.site;
  s.light.sun_position = AltitudeAzimuth{35, 160};
  s.light.sun = false;
  const DesignState back = parse_variant("v.json", variant_json_text(m, s), m);
  ASSERT_TRUE(back.light.sun_position.has_value());
  EXPECT_EQ(back.light.sun_position->altitude_deg, 35);
  EXPECT_FALSE(back.light.sun);
}

TEST(Variant, ErrorsNameTheLineAndWhatIsWrong) {
  const Model m = two_material_model();
  const std::string head = "{\n\"format\": \"colored-architecture-variant\",\n\"version\": 1,\n";
  EXPECT_EQ(error_of(head + "\"materials\": {\n\"wal\": {\"rgb\": [1, 1, 1]}}}", m)
                .rfind("v.json:5: ", 0),
            0u);
  EXPECT_NE(error_of(head + "\"materials\": {\n\"wal\": {\"rgb\": [1, 1, 1]}}}", m)
                .find("did you mean \"wall\""),
            std::string::npos);
  EXPECT_NE(error_of(head + "\"materials\": {\"wall\": {\"rgb\": [1.5, 1, 1]}}}", m).find("[0, 1]"),
            std::string::npos);
  EXPECT_NE(
      error_of(head + "\"materials\": {\"facade\": {\"rgb\": [0.1, 0.1, 0.1]}}}", m).find("fixed"),
      std::string::npos);
  EXPECT_NE(error_of(head + "\"materials\": {\"wall\": {\"transmittance\": 0.5}}}", m)
                .find("only a glazing"),
            std::string::npos);
  EXPECT_NE(error_of(head + "\"light\": {\"sky\": 16}}", m).find("must be in 1..15, got 16"),
            std::string::npos);
  EXPECT_NE(error_of("{\"format\": \"colored-architecture-variant\", \"version\": 2}", m)
                .find("version 2"),
            std::string::npos);
  EXPECT_NE(error_of(head + "\"light\": {\"sun_position\": {\"altitude\": 10, \"azimuth\": 0}, "
                            "\"date\": \"2026-01-01\"}}",
                     m)
                .find("exclude"),
            std::string::npos);
}

TEST(Variant, HexColourIsSrgb) {
  const Model m = two_material_model();
  const DesignState s = parse_variant("v.json",
                                      "{\"format\": \"colored-architecture-variant\", \"version\": "
                                      "1, \"materials\": {\"wall\": {\"hex\": \"#ff8000\"}}}",
                                      m);
  EXPECT_DOUBLE_EQ(s.materials.reflectance[0].r, 1.0);
  EXPECT_NEAR(s.materials.reflectance[0].g, 0.2158605, 1e-6);
  EXPECT_DOUBLE_EQ(s.materials.reflectance[0].b, 0.0);
}

TEST(Variant, SaveIsAtomicAndLoadReadsIt) {
  const Model m = two_material_model();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "ca-variant-test";
  std::filesystem::create_directories(dir);
  DesignState s;
  s.name = "file";
  s.materials = MaterialState::defaults(m);
  s.light.site = m.site;
  save_variant(dir / "v.json", m, s);
  EXPECT_TRUE(test::leftover_temps(dir / "v.json").empty());
  EXPECT_EQ(load_variant(dir / "v.json", m).name, "file");
  EXPECT_THROW(save_variant(dir / "no-such-folder" / "v.json", m, s), InputError);
  std::filesystem::remove_all(dir);
}

TEST(UnobstructedIrradiance, HorizontalIsSkyPlusSunAndVerticalHalfTheGround) {
  Model m = two_material_model();
  m.equations.sky_leaf_level = 5;
  m.equations.transfer_level = 2;
  const SkyDome dome(5);
  Daylight d;
  d.sky_type = 12;
  d.sun_direction = direction_from_altitude_azimuth(40, 180);
  d.diffuse_horizontal_lx = 10000;
  d.sun_normal_lx = 50000;
  const MaterialState ms = MaterialState::defaults(m);
  const LightState light = make_light_state(m, dome, d, ms);
  const Rgb up = unobstructed_irradiance(dome, light, 0.2, {0, 0, 1});
  EXPECT_NEAR(up.luminance(), 10000 + 50000 * std::sin(40 * kDegree), 1e-3);
  // Facing north (away from the sun): the sky's north half and half the ground.
  const Rgb north = unobstructed_irradiance(dome, light, 0.2, {0, 1, 0});
  const double ground = 0.2 * (10000 + 50000 * std::sin(40 * kDegree)) / 2;
  EXPECT_GT(north.luminance(), ground);
  EXPECT_LT(north.luminance(), ground + 10000);
  const Rgb south = unobstructed_irradiance(dome, light, 0.2, {0, -1, 0});
  EXPECT_GT(south.luminance(), north.luminance() + 50000 * std::cos(40 * kDegree) * 0.99);
}

}  // namespace
}  // namespace ca
