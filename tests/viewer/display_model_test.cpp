#include "viewer/display_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/base/error.h"
#include "common/colour/colour.h"
#include "tests/input_error_message.h"

namespace ca {
namespace {

// Radiance (cd/m² per channel) of diffuse surfaces of these reflectances under illuminance
// `lux` of a light of chromaticity `light` (linear sRGB, luminance 1).
std::vector<ViewSample> room_of(const std::vector<Rgb>& reflectances, double lux, const Rgb& light,
                                int copies = 50) {
  std::vector<ViewSample> out;
  for (int k = 0; k < copies; ++k)
    for (const Rgb& rho : reflectances)
      out.push_back({rho * light * (lux / kPi), light * lux, true});
  return out;
}

Lab lab_of_display(const Rgb& encoded) { return linear_to_lab(srgb_decode(encoded)); }

double chroma(const Lab& c) { return std::hypot(c.a, c.b); }

const std::vector<Rgb> kRoom = {Rgb::gray(0.8), Rgb::gray(0.5), Rgb(0.32, 0.2, 0.11),
                                Rgb(0.78, 0.8, 0.84), Rgb::gray(0.3)};

TEST(DisplayMode, ParsesBothNamesAndRejectsOthers) {
  EXPECT_EQ(parse_display_mode("perceived"), DisplayMode::Perceived);
  EXPECT_EQ(parse_display_mode("photographic"), DisplayMode::Photographic);
  EXPECT_NE(test::message_of([] { parse_display_mode("filmic"); }).find("--display: \"filmic\""),
            std::string::npos);
}

TEST(PerceivedDisplay, WhiteWallUnderWarmLightLooksWhite) {
  // A person adapted to a room lit by warm light sees its 0.8 grey wall as light and near
  // neutral, at any level from a dim to a bright room and for warm and cool light.
  for (double cct : {2700.0, 3500.0, 5000.0, 9000.0})
    for (double lux : {50.0, 300.0, 3000.0, 30000.0}) {
      const Rgb light = daylight_rgb(cct);
      const DisplayMapping m = choose_display_mapping(DisplayMode::Perceived, ExposureSetting{},
                                                      room_of(kRoom, lux, light));
      const Lab wall = lab_of_display(m.display(Rgb::gray(0.8) * light * (lux / kPi)));
      EXPECT_GE(wall.l, 65) << cct << " K, " << lux << " lx: " << m.describe();
      EXPECT_LE(chroma(wall), 10) << cct << " K, " << lux << " lx: " << m.describe();
      // Without adaptation the same light would be drawn with its full cast.
      const Lab raw = linear_to_lab(light);
      if (cct < 4000) {
        EXPECT_GT(chroma(raw), 2 * chroma(wall)) << cct;
      }
    }
}

TEST(PerceivedDisplay, KeepsTheOrderOfLightnessAndTheHueOfColours) {
  const Rgb light = daylight_rgb(4000);
  const std::vector<ViewSample> seen = room_of(kRoom, 500, light);
  const DisplayMapping m = choose_display_mapping(DisplayMode::Perceived, ExposureSetting{}, seen);
  double last = -1;
  for (double rho : {0.05, 0.1, 0.2, 0.4, 0.6, 0.8}) {
    const double l = lab_of_display(m.display(Rgb::gray(rho) * light * (500 / kPi))).l;
    EXPECT_GT(l, last) << rho;
    last = l;
  }
  // The brown floor stays warm: hue angle between red and yellow.
  const Lab floor = lab_of_display(m.display(Rgb(0.32, 0.2, 0.11) * light * (500 / kPi)));
  EXPECT_GT(floor.a, 0);
  EXPECT_GT(floor.b, 0);
  EXPECT_GT(chroma(floor), 10);
}

TEST(PerceivedDisplay, DimRoomsLookDarkerButNotInProportion) {
  // Ward's contrast-based scale: a dim room at a quarter of the light is drawn darker, by
  // less than a factor 4 in display luminance; brighter rooms are never drawn darker (above
  // about 200 lx the display's white limits them).
  const Rgb light(1, 1, 1);
  auto wall_y = [&](double lux) {
    const DisplayMapping m = choose_display_mapping(DisplayMode::Perceived, ExposureSetting{},
                                                    room_of(kRoom, lux, light));
    return srgb_decode(m.display(Rgb::gray(0.5) * (lux / kPi))).luminance();
  };
  for (double lux : {1.0, 5.0, 30.0}) {
    EXPECT_LT(wall_y(lux), wall_y(4 * lux)) << lux;
    EXPECT_GT(wall_y(lux), 0.3 * wall_y(4 * lux)) << lux;
  }
  for (double lux : {100.0, 1000.0, 10000.0})
    EXPECT_LE(wall_y(lux), wall_y(4 * lux) + 1e-12) << lux;
}

TEST(PerceivedDisplay, BrightWindowInViewIsCompressedNotTheRoomBlackened) {
  // A window 30 to 1000 times brighter than the room takes a tenth of the view: it raises
  // the adaptation, so the room is drawn darker than without it, but the white wall stays
  // light; the window is drawn brighter than any wall but not clipped to a flat white.
  const Rgb light(1, 1, 1);
  const std::vector<ViewSample> room = room_of(kRoom, 300, light, 90);
  const DisplayMapping alone =
      choose_display_mapping(DisplayMode::Perceived, ExposureSetting{}, room);
  const double wall_alone = lab_of_display(alone.display(Rgb::gray(0.8) * (300 / kPi))).l;
  for (double brighter : {30.0, 1000.0}) {
    std::vector<ViewSample> seen = room;
    for (int k = 0; k < 50; ++k) seen.push_back({Rgb::gray(300 * brighter / kPi), Rgb(), false});
    const DisplayMapping m =
        choose_display_mapping(DisplayMode::Perceived, ExposureSetting{}, seen);
    const Lab wall = lab_of_display(m.display(Rgb::gray(0.8) * (300 / kPi)));
    const Rgb window = srgb_decode(m.display(Rgb::gray(300 * brighter / kPi)));
    EXPECT_GT(wall.l, 65) << brighter << ": " << m.describe();
    EXPECT_LT(wall.l, wall_alone) << brighter;
    EXPECT_GT(window.luminance(), srgb_decode(m.display(Rgb::gray(0.8) * (300 / kPi))).luminance())
        << brighter;
    EXPECT_LT(window.luminance(), 1.0) << brighter;
  }
}

TEST(PerceivedDisplay, SunlitSpotDoesNotDarkenTheRoom) {
  // A sunlit patch on the floor, 20 times the room's light on 3 % of the view: the lightest
  // 5 % of the surfaces anchor white, so the wall stays light and the spot compresses.
  const Rgb light(1, 1, 1);
  std::vector<ViewSample> seen = room_of(kRoom, 400, light, 60);
  for (int k = 0; k < 10; ++k)
    seen.push_back({Rgb::gray(0.3) * (8000 / kPi), light * 8000.0, true});
  const DisplayMapping m = choose_display_mapping(DisplayMode::Perceived, ExposureSetting{}, seen);
  EXPECT_GT(lab_of_display(m.display(Rgb::gray(0.8) * (400 / kPi))).l, 65) << m.describe();
  EXPECT_GT(lab_of_display(m.display(Rgb::gray(0.3) * (8000 / kPi))).l,
            lab_of_display(m.display(Rgb::gray(0.8) * (400 / kPi))).l);
}

TEST(PerceivedDisplay, CurveRisesEverywhere) {
  const DisplayMapping m = choose_display_mapping(DisplayMode::Perceived, ExposureSetting{},
                                                  room_of(kRoom, 250, Rgb(1, 1, 1)));
  double last = -1e300;
  for (double l = 1e-3; l < 1e6; l *= 1.3) {
    const double d = m.log_display(l);
    EXPECT_GE(d, last) << l;
    EXPECT_LE(d, 0.0) << l;
    last = d;
  }
}

TEST(PerceivedDisplay, OnlyWhatIsSeenCounts) {
  // The mapping depends on the samples alone: the same view with its pixels in another order
  // or given twice maps the same.
  const std::vector<ViewSample> seen = room_of(kRoom, 700, daylight_rgb(3000), 3);
  std::vector<ViewSample> twice = seen, reversed(seen.rbegin(), seen.rend());
  twice.insert(twice.end(), seen.begin(), seen.end());
  const Rgb probe = Rgb(0.4, 0.3, 0.2) * (700 / kPi);
  const Rgb a = choose_display_mapping(DisplayMode::Perceived, {}, seen).display(probe);
  const Rgb b = choose_display_mapping(DisplayMode::Perceived, {}, twice).display(probe);
  const Rgb c = choose_display_mapping(DisplayMode::Perceived, {}, reversed).display(probe);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a[k], b[k], 1e-9);
    EXPECT_NEAR(a[k], c[k], 1e-9);
  }
}

TEST(PerceivedDisplay, TheOutsideDoesNotAdaptTheEye) {
  // Sky and what is seen through a window (bright, bluish) take no part in the adaptation:
  // the room adapts as without them, in luminance and in colour. A view of the outside
  // alone adapts to it.
  const std::vector<ViewSample> room = room_of(kRoom, 300, daylight_rgb(3000), 3);
  std::vector<ViewSample> with_window = room;
  for (int i = 0; i < 2000; ++i) {
    ViewSample sky;
    sky.radiance = Rgb(0.7, 0.9, 1.4) * (4000.0 + i);
    sky.surface = false;
    sky.outside = true;
    with_window.push_back(sky);
  }
  const DisplayMapping a = choose_display_mapping(DisplayMode::Perceived, {}, room);
  const DisplayMapping b = choose_display_mapping(DisplayMode::Perceived, {}, with_window);
  EXPECT_NEAR(b.adapting_luminance, a.adapting_luminance, 1e-9 * a.adapting_luminance);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(b.adapting_white[k], a.adapting_white[k], 1e-12);
  const std::vector<ViewSample> sky_only(with_window.begin() + std::ptrdiff_t(room.size()),
                                         with_window.end());
  const DisplayMapping c = choose_display_mapping(DisplayMode::Perceived, {}, sky_only);
  EXPECT_GT(c.adapting_luminance, 4000);
}

TEST(PhotographicDisplay, IsTheExposureAndReinhardCurve) {
  const std::vector<ViewSample> seen = room_of(kRoom, 400, Rgb(1, 1, 1));
  const DisplayMapping m =
      choose_display_mapping(DisplayMode::Photographic, ExposureSetting{}, seen);
  std::vector<double> y;
  for (const ViewSample& c : seen) y.push_back(c.radiance.luminance());
  EXPECT_NEAR(m.ev, choose_ev(ExposureSetting{}, y, std::vector<double>(y.size(), 1.0)), 1e-12);
  const Rgb probe(3, 2, 1);
  const Rgb want = tone_map(probe, exposure_scale_of_ev(m.ev)), got = m.display(probe);
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(got[k], want[k]);
  const DisplayMapping manual =
      choose_display_mapping(DisplayMode::Photographic, ExposureSetting::parse("7.25"), seen);
  EXPECT_EQ(manual.ev, 7.25);
}

}  // namespace
}  // namespace ca
