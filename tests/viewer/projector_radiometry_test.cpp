// Radiometric calibration (viewer/projector_radiometry.h) with a simulated camera: a wall
// with a coloured panel and a grey reference card, lit by a projector with a black level and
// ambient light, photographed through a camera response with noise and 12-bit values, its
// pixels mixing neighbouring projector pixels.
#include "viewer/projector_radiometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "common/base/error.h"
#include "common/colour/colour.h"
#include "common/file/json_reader.h"
#include "tests/input_error_message.h"
#include "viewer/projector_calibration.h"

namespace ca {
namespace {

ProjectorCalibration calibration(const std::string& text) {
  const JsonDocument doc("c.json", text);
  return parse_projector_calibration(doc);
}

// The wall y = 0, seen from the south; x east, z up.
struct Wall {
  Rgb at(double x, double z) const {
    if (x > 1.0 && x < 1.4 && z > 1.0 && z < 1.4) return card;
    if (x > 2.5 && x < 3.5 && z > 0.5 && z < 1.5) return Rgb(0.6, 0.3, 0.25);
    return Rgb(0.7, 0.68, 0.6);
  }
  Rgb card{0.18, 0.18, 0.18};
};

std::optional<Vec3> on_wall(const ProjectorCalibration& c, const glm::dvec2& pixel) {
  const auto n = c.normalised(pixel);
  if (!n) return std::nullopt;
  const Vec3 d = c.direction(*n);
  if (!(d.y > 0)) return std::nullopt;
  return c.position + d * (-c.position.y / d.y);
}

struct Bench {
  ProjectorCalibration projector = calibration(
      "{\"resolution\": [128, 80], \"intrinsics\": {\"fx\": 110, \"fy\": 110, \"cx\": 63.5, "
      "\"cy\": 39.5}, \"distortion\": [-0.03, 0, 0, 0, 0], \"pose\": {\"position\": [2.0, -3.0, "
      "1.25], \"target\": [2.0, 0, 1.25]}, \"output\": {\"flux_lm\": 2000, \"white\": [1, 0.95, "
      "0.9], \"gamma\": 2.4, \"black_level\": 0.004}}");
  ProjectorCalibration camera = calibration(
      "{\"resolution\": [240, 160], \"intrinsics\": {\"fx\": 170, \"fy\": 170, \"cx\": 119.5, "
      "\"cy\": 79.5}, \"pose\": {\"position\": [1.4, -2.6, 1.5], \"target\": [2.1, 0, 1.2]}, "
      "\"output\": {\"flux_lm\": 1}}");
  Wall wall;
  double ambient_lx = 15;
  Rgb camera_gain{0.011, 0.010, 0.012};  // camera value per cd/m² before its response
  double camera_gamma = 2.2, noise = 0.002;

  // The illuminance of full white across each projector pixel, from its footprint on the wall.
  std::vector<float> full_white_lx() const {
    const int w = projector.intrinsics.width, h = projector.intrinsics.height;
    std::vector<float> e(std::size_t(w) * h, 0.f);
    const double flux = projector.output.flux_lm / double(w * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const auto a = on_wall(projector, {x - 0.5, y - 0.5}),
                   b = on_wall(projector, {x + 0.5, y - 0.5}),
                   c = on_wall(projector, {x + 0.5, y + 0.5}),
                   d = on_wall(projector, {x - 0.5, y + 0.5});
        if (!a || !b || !c || !d) continue;
        const double area = 0.5 * glm::length(glm::cross(*c - *a, *b - *a)) +
                            0.5 * glm::length(glm::cross(*d - *a, *c - *a));
        e[std::size_t(y) * w + x] = float(flux / area);
      }
    return e;
  }

  // What the camera records for pattern `index`: 2 × 2 samples per pixel, each the radiance
  // of the wall point under the projector pixel that lights it, then gain, response, noise
  // and 12 bits.
  Capture shoot(const RadiometricPatterns& p, int index, const std::vector<float>& e,
                std::mt19937& rng) const {
    std::normal_distribution<double> noise_of(0, noise);
    const int w = camera.intrinsics.width, h = camera.intrinsics.height;
    std::vector<Rgb> values;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        Rgb radiance(0, 0, 0);
        for (int s = 0; s < 4; ++s) {
          const auto point = on_wall(camera, {x - 0.25 + 0.5 * (s % 2), y - 0.25 + 0.5 * (s / 2)});
          if (!point) continue;
          const Rgb rho = wall.at(point->x, point->z);
          Rgb light = Rgb(1, 1, 1) * ambient_lx;
          const auto px = projector.project(*point);
          if (px) {
            const long u = std::lround(px->x), v = std::lround(px->y);
            if (u >= 0 && v >= 0 && u < p.width && v < p.height) {
              const double input = p.input(index, int(u), int(v));
              const double full = e[std::size_t(v) * p.width + std::size_t(u)];
              for (int c = 0; c < 3; ++c)
                light[c] += index == 0 ? 0.0
                                       : full * projector.output.white[c] *
                                             projector.output.response.light(c, input);
            }
          }
          radiance += rho * light / kPi / 4.0;
        }
        Rgb v;
        for (int c = 0; c < 3; ++c) {
          const double linear = std::clamp(camera_gain[c] * radiance[c], 0.0, 1.0);
          const double encoded = std::pow(linear, 1 / camera_gamma) + noise_of(rng);
          v[c] = std::round(std::clamp(encoded, 0.0, 1.0) * 4095) / 4095;
        }
        values.push_back(v);
      }
    return linearise(w, h, values, ProjectorResponse::gamma(camera_gamma));
  }
};

TEST(ProjectorRadiometry, GrayCodeStripesNumberEveryPixel) {
  const RadiometricPatterns p(100, 37, {0, 0.5, 1});
  EXPECT_EQ(p.column_bits, 7);
  EXPECT_EQ(p.row_bits, 6);
  EXPECT_EQ(p.count(), 1 + 3 + 2 * (7 + 6));
  for (int x = 0; x < 100; x += 7) {
    int gray = 0;
    for (int b = 0; b < p.column_bits; ++b) {
      const double on = p.input(4 + 2 * b, x, 5), inverse = p.input(5 + 2 * b, x, 5);
      EXPECT_EQ(on + inverse, 1.0);
      gray = (gray << 1) | (on > 0.5);
    }
    EXPECT_EQ(gray, x ^ (x >> 1));
  }
}

TEST(ProjectorRadiometry, SimulatedCameraGivesTheResponseAndTheReflectance) {
  const Bench s;
  const RadiometricPatterns p(128, 80, {0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1});
  const std::vector<float> e = s.full_white_lx();
  std::mt19937 rng(4);
  std::vector<Capture> captures;
  for (int i = 0; i < p.count(); ++i) captures.push_back(s.shoot(p, i, e, rng));
  // The card's projector pixels, one pixel inside its edges.
  const auto lo = s.projector.project(Vec3(1.0, 0, 1.4));
  const auto hi = s.projector.project(Vec3(1.4, 0, 1.0));
  ASSERT_TRUE(lo && hi);
  ReferenceCard card;
  card.x0 = int(std::ceil(lo->x)) + 1;
  card.y0 = int(std::ceil(lo->y)) + 1;
  card.x1 = int(std::floor(hi->x)) - 1;
  card.y1 = int(std::floor(hi->y)) - 1;
  card.reflectance = s.wall.card;
  const RadiometryResult r = calibrate_radiometry(p, captures, e, card);

  // The response, relative to full white: the black level included, every channel.
  for (int c = 0; c < 3; ++c)
    for (std::size_t k = 0; k < p.levels.size(); ++k)
      EXPECT_NEAR(r.light[c][k], s.projector.output.response.light(c, p.levels[k]), 0.006)
          << "channel " << c << " level " << p.levels[k];
  EXPECT_NEAR(r.response().input_for(1, 0.25), s.projector.output.response.input_for(1, 0.25),
              0.01);

  // The reflectance per projector pixel, away from the panel's and the card's edges.
  EXPECT_GT(r.seen_fraction, 0.5);
  std::vector<double> error;
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const std::size_t j = std::size_t(y) * p.width + std::size_t(x);
      if (!r.seen[j]) continue;
      const auto centre = on_wall(s.projector, {x, y});
      bool uniform = true;
      for (int k = 0; k < 9; ++k) {
        const auto q = on_wall(s.projector, {x - 1.0 + k % 3, y - 1.0 + k / 3});
        uniform &= q && s.wall.at(q->x, q->z).r == s.wall.at(centre->x, centre->z).r;
      }
      if (!uniform) continue;
      error.push_back(delta_e00(r.reflectance[j], s.wall.at(centre->x, centre->z)));
    }
  ASSERT_GT(error.size(), 2000u);
  std::sort(error.begin(), error.end());
  const double p95 = error[std::size_t(0.95 * double(error.size() - 1))];
  std::cout << "reflectance dE00 median " << error[error.size() / 2] << ", p95 " << p95 << " over "
            << error.size() << " projector pixels; seen " << r.seen_fraction * 100 << " %\n";
  EXPECT_LT(p95, 1.5);
  // The PNG for --projector-surface: projector size, sRGB.
  const Image png = r.surface_image();
  EXPECT_EQ(png.width, 128);
  EXPECT_EQ(png.height, 80);
}

TEST(ProjectorRadiometry, MissingPicturesAndAnUnseenCardAreRefused) {
  const RadiometricPatterns p(16, 16, {0, 1});
  std::vector<Capture> few(3, Capture{4, 4, std::vector<Rgb>(16)});
  const std::vector<float> e(256, 1.f);
  EXPECT_NE(test::message_of([&] {
              calibrate_radiometry(p, few, e, ReferenceCard{});
            }).find("3 camera pictures for 19 patterns"),
            std::string::npos);
  std::vector<Capture> dark(std::size_t(p.count()), Capture{4, 4, std::vector<Rgb>(16)});
  EXPECT_NE(test::message_of([&] {
              calibrate_radiometry(p, dark, e, ReferenceCard{});
            }).find("no camera pixel decodes"),
            std::string::npos);
  EXPECT_NE(test::message_of([] {
              RadiometricPatterns(16, 16, {0.1, 1});
            }).find("rise from 0 to 1"),
            std::string::npos);
}

}  // namespace
}  // namespace ca
