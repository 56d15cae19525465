#include "common/light/sun.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/base/error.h"

namespace ca {
namespace {

// The worked example of Reda & Andreas (NREL/TP-560-34302), Table A5.1.
SolarObserver spa_example_observer() {
  SolarObserver o;
  o.latitude_deg = 39.742476;
  o.longitude_deg = -105.1786;
  o.timezone_h = -7;
  o.elevation_m = 1830.14;
  o.pressure_mbar = 820;
  o.temperature_c = 11;
  o.delta_t_s = 67;
  return o;
}
constexpr LocalDate kSpaExampleDate{2003, 10, 17};
constexpr LocalTime kSpaExampleTime{12, 30, 30};

double hms(int h, int m, double s) { return h + m / 60.0 + s / 3600.0; }

TEST(SolarPosition, MatchesSpaPaperExample) {
  const SolarPosition p = solar_position(spa_example_observer(), kSpaExampleDate, kSpaExampleTime);
  EXPECT_NEAR(p.zenith_deg, 50.111622, 1e-6);
  EXPECT_NEAR(p.azimuth_deg, 194.340241, 1e-6);
  EXPECT_NEAR(p.altitude_deg, 90 - 50.111622, 1e-6);
}

TEST(SolarPosition, MatchesSpaPaperIntermediates) {
  // Topocentric declination δ′ and the unrefracted altitude e0 of the paper's example.
  const SolarPosition p = solar_position(spa_example_observer(), kSpaExampleDate, kSpaExampleTime);
  EXPECT_NEAR(p.declination_deg, -9.316179, 1e-6);
  EXPECT_NEAR(p.right_ascension_deg, 202.22704, 1e-5);
  EXPECT_NEAR(p.true_altitude_deg, 39.872046, 1e-6);
  EXPECT_NEAR(p.earth_sun_distance_au, 0.9965422974, 1e-9);
  // NREL's published SPA output for this example gives E = 14.641503 min.
  EXPECT_NEAR(p.equation_of_time_min, 14.641503, 1e-3);
}

TEST(SunTimes, SpaUtcDayMatchesSpaPaperExample) {
  const SunTimes t = sun_times_spa_utc_day(spa_example_observer(), kSpaExampleDate);
  ASSERT_EQ(t.kind, DayKind::Normal);
  ASSERT_TRUE(t.sunrise_h && t.sunset_h);
  const double two_seconds = 2.0 / 3600;
  EXPECT_NEAR(*t.sunrise_h, hms(6, 12, 43), two_seconds);
  EXPECT_NEAR(t.transit_h, hms(11, 46, 4.97), two_seconds);
  EXPECT_NEAR(*t.sunset_h, hms(17, 20, 19), two_seconds);
}

TEST(SunTimes, LocalDayAgreesWithThePaperWhereItsUtcDayHoldsTheEvent) {
  // Sunrise and transit of the 17th fall in the UTC day of the 17th, so both conventions
  // give the paper's values; the local sunset (00:18 UTC on the 18th) is the paper's
  // method's sunset for the 18th, not the one it prints for the 17th.
  const SolarObserver o = spa_example_observer();
  const SunTimes t = sun_times(o, kSpaExampleDate);
  ASSERT_EQ(t.kind, DayKind::Normal);
  const double two_seconds = 2.0 / 3600;
  EXPECT_NEAR(*t.sunrise_h, hms(6, 12, 43), two_seconds);
  EXPECT_NEAR(t.transit_h, hms(11, 46, 4.97), two_seconds);
  const SunTimes next_utc_day = sun_times_spa_utc_day(o, {2003, 10, 18});
  EXPECT_NEAR(*t.sunset_h, *next_utc_day.sunset_h, two_seconds);
  EXPECT_LT(*t.sunset_h, hms(17, 20, 19) - 60.0 / 3600);
}

TEST(SunTimes, SunAtRiseAndSetIsOnTheApparentHorizon) {
  // A.2 defines rise and set by the unrefracted centre at −0.8333° (standard refraction plus
  // the sun's radius), so the check is on the true altitude.
  const SolarObserver o = spa_example_observer();
  const SunTimes t = sun_times(o, kSpaExampleDate);
  const SolarPosition rise = solar_position(o, kSpaExampleDate, *t.sunrise_h);
  const SolarPosition set = solar_position(o, kSpaExampleDate, *t.sunset_h);
  EXPECT_NEAR(rise.true_altitude_deg, -0.8333, 0.01);
  EXPECT_NEAR(set.true_altitude_deg, -0.8333, 0.01);
  EXPECT_LT(rise.azimuth_deg, 180);
  EXPECT_GT(set.azimuth_deg, 180);
}

TEST(SunTimes, PolarNightHasNoSunrise) {
  SolarObserver o;
  o.latitude_deg = 78.22;  // Longyearbyen
  o.longitude_deg = 15.65;
  o.timezone_h = 1;
  const SunTimes t = sun_times(o, {2025, 12, 21});
  EXPECT_EQ(t.kind, DayKind::PolarNight);
  EXPECT_FALSE(t.sunrise_h);
  EXPECT_FALSE(t.sunset_h);
  EXPECT_TRUE(sun_path(o, {2025, 12, 21}).empty());
  EXPECT_LT(solar_position(o, {2025, 12, 21}, t.transit_h).altitude_deg, 0);
}

TEST(SunTimes, PolarDayHasNoSunset) {
  SolarObserver o;
  o.latitude_deg = 78.22;
  o.longitude_deg = 15.65;
  o.timezone_h = 1;
  const SunTimes t = sun_times(o, {2025, 6, 21});
  EXPECT_EQ(t.kind, DayKind::PolarDay);
  EXPECT_FALSE(t.sunset_h);
  const auto path = sun_path(o, {2025, 6, 21}, 60);
  ASSERT_EQ(path.size(), 25u);
  for (const SunPathPoint& q : path) EXPECT_GT(q.position.altitude_deg, 0) << q.local_hours;
}

TEST(SunPath, RunsFromSunriseToSunsetOnTheStepGrid) {
  const SolarObserver o = spa_example_observer();
  const SunTimes t = sun_times(o, kSpaExampleDate);
  const auto path = sun_path(o, kSpaExampleDate, 10);
  ASSERT_GE(path.size(), 3u);
  EXPECT_DOUBLE_EQ(path.front().local_hours, *t.sunrise_h);
  EXPECT_DOUBLE_EQ(path.back().local_hours, *t.sunset_h);
  // Sunrise 06:12:43 → the first grid point is 06:20; sunset 17:18:52 → the last is 17:10.
  EXPECT_NEAR(path[1].local_hours, hms(6, 20, 0), 1e-9);
  EXPECT_NEAR(path[path.size() - 2].local_hours, hms(17, 10, 0), 1e-9);
  EXPECT_EQ(path.size(), 68u);  // 06:20 .. 17:10 is 66 points, plus both ends
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    EXPECT_GT(path[i].position.altitude_deg, 0);
    EXPECT_GT(path[i].local_hours, path[i - 1].local_hours);
  }
  EXPECT_THROW(sun_path(o, kSpaExampleDate, 0), InputError);
}

TEST(SolarPosition, DirectionMatchesAltitudeAndAzimuth) {
  SolarPosition p;
  p.altitude_deg = 0;
  p.azimuth_deg = 90;  // east
  const Vec3 east = p.direction();
  EXPECT_NEAR(east.x, 1, 1e-12);
  EXPECT_NEAR(east.y, 0, 1e-12);
  EXPECT_NEAR(east.z, 0, 1e-12);
  p.altitude_deg = 30;
  p.azimuth_deg = 180;  // south, 30° up
  const Vec3 south = p.direction();
  EXPECT_NEAR(south.x, 0, 1e-12);
  EXPECT_NEAR(south.y, -std::cos(30 * kDegree), 1e-12);
  EXPECT_NEAR(south.z, 0.5, 1e-12);
  const SolarPosition q = solar_position(spa_example_observer(), kSpaExampleDate, kSpaExampleTime);
  EXPECT_NEAR(glm::length(q.direction()), 1, 1e-12);
  EXPECT_NEAR(std::asin(q.direction().z) / kDegree, q.altitude_deg, 1e-9);
}

TEST(SolarPosition, RejectsOutOfRangeInput) {
  SolarObserver o = spa_example_observer();
  o.latitude_deg = 91;
  EXPECT_THROW(solar_position(o, kSpaExampleDate, 12.0), InputError);
  EXPECT_THROW(solar_position(spa_example_observer(), {2026, 2, 30}, 12.0), InputError);
}

TEST(Observer, SiteDefaultsUseTheStandardAtmosphere) {
  Site site;
  site.latitude = 39.742476;
  site.longitude = -105.1786;
  site.timezone = -7;
  site.elevation = 1830.14;
  const SolarObserver o = solar_observer(site);
  EXPECT_NEAR(o.pressure_mbar, 811.86, 0.01);  // ISA at 1830.14 m
  EXPECT_NEAR(standard_pressure_mbar(0), 1013.25, 1e-9);
  EXPECT_DOUBLE_EQ(o.delta_t_s, kDefaultDeltaT);
  EXPECT_DOUBLE_EQ(o.temperature_c, kDefaultTemperatureC);
  // Pressure only shifts refraction: the example's zenith moves by well under 0.001°.
  const SolarPosition p = solar_position(site, kSpaExampleDate, kSpaExampleTime);
  EXPECT_NEAR(p.zenith_deg, 50.111622, 1e-3);
}

TEST(ParseDate, AcceptsLeapDayAndRejectsImpossibleDays) {
  const LocalDate d = parse_date("2024-02-29");
  EXPECT_EQ(d.year, 2024);
  EXPECT_EQ(d.month, 2);
  EXPECT_EQ(d.day, 29);
  EXPECT_THROW(parse_date("2023-02-29"), InputError);
  try {
    parse_date("2026-02-30");
    FAIL() << "2026-02-30 was accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "date \"2026-02-30\": day 30 is outside 1..28 for February 2026");
  }
  EXPECT_THROW(parse_date("2026-13-01"), InputError);
  EXPECT_THROW(parse_date("2026-1-01"), InputError);
  EXPECT_THROW(parse_date("2026-01-01x"), InputError);
  EXPECT_THROW(parse_date(""), InputError);
}

TEST(ParseTime, AcceptsMinutesOrSecondsAndRejectsOutOfRange) {
  const LocalTime a = parse_time("12:30");
  EXPECT_EQ(a.hour, 12);
  EXPECT_EQ(a.minute, 30);
  EXPECT_EQ(a.second, 0);
  EXPECT_DOUBLE_EQ(parse_time("12:30:30").hours(), hms(12, 30, 30));
  EXPECT_DOUBLE_EQ(parse_time("00:00:59.5").second, 59.5);
  EXPECT_THROW(parse_time("24:00"), InputError);
  EXPECT_THROW(parse_time("12:60"), InputError);
  EXPECT_THROW(parse_time("12:30:60"), InputError);
  EXPECT_THROW(parse_time("12:3"), InputError);
  EXPECT_THROW(parse_time("-1:30"), InputError);
  EXPECT_THROW(parse_time("noon"), InputError);
}

TEST(FormatTime, RoundsToTheSecondAndWraps) {
  EXPECT_EQ(format_time_of_day(hms(11, 46, 4.97)), "11:46:05");
  EXPECT_EQ(format_time_of_day(hms(23, 59, 59.7)), "00:00:00");
  EXPECT_EQ(format_time_of_day(-1), "23:00:00");
}

TEST(Calendar, DayOfYearCountsLeapDays) {
  EXPECT_EQ(day_of_year({2023, 3, 1}), 60);
  EXPECT_EQ(day_of_year({2024, 3, 1}), 61);
  EXPECT_EQ(day_of_year({2024, 12, 31}), 366);
  EXPECT_FALSE(is_leap_year(1900));
  EXPECT_TRUE(is_leap_year(2000));
}

TEST(SunLight, ZeroBelowTheHorizon) {
  EXPECT_EQ(sun_normal_illuminance_lx(-5.0), 0.0);
  EXPECT_EQ(sun_normal_illuminance_lx(0.0), 0.0);
  EXPECT_GT(sun_normal_illuminance_lx(0.5), 0.0);
}

TEST(SunLight, IncreasesWithAltitudeAndDecreasesWithTurbidity) {
  double previous = 0;
  for (double alt = 1; alt <= 90; alt += 1) {
    const double e = sun_normal_illuminance_lx(alt);
    EXPECT_GT(e, previous) << alt;
    previous = e;
  }
  EXPECT_LT(previous, kSolarIlluminanceConstantLx);
  EXPECT_GT(previous, 80e3);  // ~99 klx at the zenith for T_v = 3
  EXPECT_GT(sun_normal_illuminance_lx(40, 2), sun_normal_illuminance_lx(40, 3));
  EXPECT_GT(sun_normal_illuminance_lx(40, 3), sun_normal_illuminance_lx(40, 6));
}

TEST(SunLight, FollowsTheEarthSunDistance) {
  // Perihelion (Jan 3) is ~6.7% brighter than aphelion (early July).
  EXPECT_NEAR(earth_orbit_factor(3) / earth_orbit_factor(186), 1.069, 0.003);
  const SolarObserver o = spa_example_observer();
  const SolarPosition p = solar_position(o, kSpaExampleDate, kSpaExampleTime);
  const double r = p.earth_sun_distance_au;
  EXPECT_NEAR(earth_orbit_factor(day_of_year(kSpaExampleDate)), 1 / (r * r), 1e-3);
  EXPECT_DOUBLE_EQ(sun_normal_illuminance_lx(p, o),
                   sun_normal_illuminance_lx(p.altitude_deg, kDefaultLuminousTurbidity, 1 / (r * r),
                                             o.pressure_mbar));
}

TEST(SunLight, CctWarmsTowardsTheHorizon) {
  const double zenith = sun_cct_k(90);
  EXPECT_GT(zenith, 4500);
  EXPECT_LT(zenith, 5800);
  EXPECT_LT(sun_cct_k(5), sun_cct_k(30));
  EXPECT_LT(sun_cct_k(30), zenith);
  EXPECT_LT(sun_cct_k(30, 5), sun_cct_k(30, 2));
  EXPECT_GE(sun_cct_k(-10), 1000);
  EXPECT_DOUBLE_EQ(sun_cct_k(-10), sun_cct_k(0));
}

}  // namespace
}  // namespace ca
