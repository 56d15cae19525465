// Luminaire photometry from IES LM-63 and EULUMDAT files (common/light/photometry.h).
#include "common/light/photometry.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/base/error.h"
#include "tests/common/photometry_files.h"

namespace ca {
namespace {

using test::cosine_downlight;
using test::steps;

std::filesystem::path write(const std::string& name, const std::string& text) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "ca-photometry-test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

// The message of the InputError that `f` throws.
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

constexpr double kI0 = 800;

TEST(Photometry, IesTableIsReadAtItsAnglesAndInterpolatedBetween) {
  const auto f = cosine_downlight(kI0, 0.4);
  const Photometry p = Photometry::parse_ies(
      test::ies_text(steps(0, 180, 15), steps(0, 180, 2.5), f, 2500), "a.ies");
  for (double c : {0.0, 45.0, 90.0, 165.0})
    for (double g : {0.0, 30.0, 62.5, 87.5})
      EXPECT_NEAR(p.intensity_cd(c, g), f(c, g), 1e-9) << c << " " << g;
  // Mirrored about C0–C180: C 200 is C 160, C −30 is C 30.
  EXPECT_NEAR(p.intensity_cd(200, 40), p.intensity_cd(160, 40), 1e-9);
  EXPECT_NEAR(p.intensity_cd(-30, 40), p.intensity_cd(30, 40), 1e-9);
  // Bilinear between the table's angles: close to the smooth function, within the
  // curvature's Δ²/8 of 15° planes (0.4 I0 sin γ cos γ · 0.0086 ≈ 1.4 cd here).
  EXPECT_NEAR(p.intensity_cd(7.5, 41.25), f(7.5, 41.25), 2.5e-3 * kI0);
  EXPECT_EQ(p.intensity_cd(10, 120), 0);
  // ∫ I dω = π I0 whatever the asymmetry; the header's lamp lumens are its stated flux.
  EXPECT_NEAR(p.luminaire_flux_lm(), kPi * kI0, 1e-3 * kPi * kI0);
  EXPECT_EQ(p.stated_flux_lm(), 2500);
  // The largest of cos γ (1 + 0.4 sin γ) is 1.0687, at sin γ = 0.3187.
  EXPECT_NEAR(p.max_intensity_cd(), 1.0687 * kI0, 1e-3 * kI0);
}

TEST(Photometry, IesSymmetriesGiveTheSameLuminaire) {
  const auto rotational = cosine_downlight(kI0, 0.0);
  const Photometry one =
      Photometry::parse_ies(test::ies_text({0}, steps(0, 90, 5), rotational, -1), "one.ies");
  const Photometry quadrant = Photometry::parse_ies(
      test::ies_text(steps(0, 90, 30), steps(0, 90, 5), rotational, -1), "quadrant.ies");
  const Photometry full = Photometry::parse_ies(
      test::ies_text(steps(0, 360, 45), steps(0, 90, 5), rotational, -1, 2.5), "full.ies");
  for (double c : {0.0, 100.0, 250.0, 359.0})
    for (double g : {0.0, 33.0, 89.0}) {
      EXPECT_NEAR(one.intensity_cd(c, g), quadrant.intensity_cd(c, g), 1e-9);
      EXPECT_NEAR(one.intensity_cd(c, g), full.intensity_cd(c, g), 1e-9);
    }
  EXPECT_EQ(one.stated_flux_lm(), 0);  // absolute photometry states no lamp flux
  EXPECT_NEAR(one.luminaire_flux_lm(), kPi * kI0, 2e-3 * kPi * kI0);
  // A full table without C360 wraps from its last plane back to C0.
  const auto skew = [](double c, double g) { return g < 90 ? 100 + c : 0.0; };
  const Photometry wrap =
      Photometry::parse_ies(test::ies_text(steps(0, 270, 90), steps(0, 90, 45), skew, -1), "w.ies");
  EXPECT_NEAR(wrap.intensity_cd(315, 0), 0.5 * (370 + 100), 1e-9);
}

TEST(Photometry, EulumdatReadsLikeTheSameIesTable) {
  const auto f = cosine_downlight(kI0, 0.4);
  const Photometry ies =
      Photometry::parse_ies(test::ies_text(steps(0, 180, 15), steps(0, 180, 2.5), f, -1), "a.ies");
  for (const int isym : {0, 2}) {
    // Lamps of 4000 lm behind a light output ratio that gives π I0 out of the luminaire.
    const double lor = 100 * kPi * kI0 / 4000;
    const Photometry ldt =
        Photometry::parse_eulumdat(test::eulumdat_text(24, 73, isym, f, 4000, lor), "a.ldt");
    for (double c : {0.0, 37.0, 90.0, 200.0, 300.0})
      for (double g : {0.0, 20.0, 61.0, 89.0})
        EXPECT_NEAR(ldt.intensity_cd(c, g), ies.intensity_cd(c, g), 1e-6 * kI0) << isym;
    // Energy: the integral of the table against the file's own (LOR × lamp flux).
    EXPECT_NEAR(ldt.luminaire_flux_lm(), ldt.stated_flux_lm(), 2e-3 * ldt.stated_flux_lm());
  }
}

TEST(Photometry, ReadChoosesTheFormatByExtension) {
  const auto f = cosine_downlight(kI0, 0);
  const Photometry a =
      Photometry::read(write("lamp.ies", test::ies_text({0}, steps(0, 90, 10), f, -1)));
  const Photometry b =
      Photometry::read(write("lamp.LDT", test::eulumdat_text(4, 19, 1, f, 1000, 50)));
  EXPECT_NEAR(a.intensity_cd(0, 30), b.intensity_cd(0, 30), 1e-9 * kI0);
  EXPECT_NE(error_of([] { Photometry::read(write("lamp.txt", "x")); }).find(".ies"),
            std::string::npos);
  EXPECT_NE(error_of([] { Photometry::read("/nonexistent/lamp.ies"); }).find("cannot read"),
            std::string::npos);
}

TEST(Photometry, BrokenFilesSayWhereAndWhat) {
  const auto f = cosine_downlight(kI0, 0);
  const std::string good = test::ies_text({0}, steps(0, 90, 30), f, -1);
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  auto ies_error = [&](const std::string& text) {
    return error_of([&] { Photometry::parse_ies(text, "bad.ies"); });
  };
  EXPECT_EQ(ies_error(replace("TILT=NONE", "TILT=INCLUDE")).rfind("bad.ies:4: TILT=INCLUDE", 0),
            0u);
  EXPECT_NE(ies_error(replace(" 1 2 0.1", " 2 2 0.1")).find("type B is not supported"),
            std::string::npos);
  EXPECT_EQ(ies_error(replace("0 30 60 90", "0 30 x 90"))
                .rfind("bad.ies:7: vertical angle 3 must be a number, got \"x\"", 0),
            0u);
  EXPECT_NE(ies_error(replace("0 30 60 90", "0 60 30 90")).find("must increase"),
            std::string::npos);
  EXPECT_NE(ies_error(good.substr(0, good.rfind("400"))).find("the file ends before"),
            std::string::npos);
  EXPECT_NE(ies_error(good + "5\n").find("more values"), std::string::npos);
  EXPECT_NE(ies_error("IESNA:LM-63-2002\n[TEST] x\n").find("no TILT= line"), std::string::npos);
  EXPECT_NE(ies_error(replace("1 -1 1 4", "1 -1 0 4")).find("multiplier must be above 0"),
            std::string::npos);
  const std::string ldt = test::eulumdat_text(4, 19, 1, f, 1000, 50);
  const std::string bad_ldt = test::eulumdat_text(4, 19, 9, f, 1000, 50);  // Isym 9, line 3
  EXPECT_EQ(error_of([&] {
              Photometry::parse_eulumdat(bad_ldt, "bad.ldt");
            }).rfind("bad.ldt:3: the symmetry indicator Isym must be a whole number in 0..4", 0),
            0u);
  EXPECT_NE(error_of([&] {
              Photometry::parse_eulumdat(ldt.substr(0, ldt.size() / 2), "bad.ldt");
            }).find("the file ends before"),
            std::string::npos);
}

TEST(LuminaireDistribution, OrientationTurnsTheTableIntoTheScene) {
  const auto f = cosine_downlight(kI0, 0.5);
  Photometry p =
      Photometry::parse_ies(test::ies_text(steps(0, 180, 10), steps(0, 180, 5), f, -1), "a.ies");
  const double flux = p.luminaire_flux_lm();
  // Aimed down, C0 towards east (+x): C90 is north (+y).
  const LuminaireDistribution down(p, Vec3(0, 0, -1), Vec3(1, 0, 0));
  // At the nadir C is undefined and the table has one value.
  auto expect = [&](const LuminaireDistribution& l, const Vec3& d, double c, double g) {
    EXPECT_NEAR(l.relative(glm::normalize(d)), 4 * kPi * f(c, g) / flux, 1e-9);
  };
  expect(down, {0, 0, -1}, 0, 0);
  expect(down, {1, 0, -1}, 0, 45);
  expect(down, {0, 1, -1}, 90, 45);
  expect(down, {-1, 0, -1}, 180, 45);
  EXPECT_EQ(down.relative(Vec3(0, 0, 1)), 0);
  // Aimed at the west wall with C0 up: straight west is γ 0, up is C0 at γ 90 (dark), a
  // direction west and up is in the C0 plane.
  const LuminaireDistribution wall(p, Vec3(-1, 0, 0), Vec3(0, 0, 1));
  expect(wall, {-1, 0, 0}, 0, 0);
  expect(wall, {-1, 0, 1}, 0, 45);
  expect(wall, {-1, 0, -1}, 180, 45);
  // Isotropic on average: the mean of relative() over the sphere is 1.
  double sum = 0;
  const int n = 400;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double z = -1 + (2.0 * i + 1) / n, phi = 2 * kPi * (j + 0.5) / n;
      const double r = std::sqrt(1 - z * z);
      sum += down.relative(Vec3(r * std::cos(phi), r * std::sin(phi), z));
    }
  EXPECT_NEAR(sum / (n * n), 1.0, 2e-3);
  EXPECT_NEAR(down.max_relative(), 4 * kPi * p.max_intensity_cd() / flux, 1e-9);
}

}  // namespace
}  // namespace ca
