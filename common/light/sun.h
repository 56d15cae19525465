// The sun: its position for a date, time and site, its rise/transit/set times, and its light.
//
// Position: the Solar Position Algorithm (SPA) of I. Reda and A. Andreas, "Solar Position
// Algorithm for Solar Radiation Applications", NREL/TP-560-34302 (2003, revised 2008);
// Solar Energy 76(5):577-589 (2004). Uncertainty ±0.0003° for the years -2000..6000.
// Rise/transit/set: the same report's appendix A.2.
//
// Angles in degrees. Azimuth is measured from north towards east, 0..360 (as in the SPA).
// Times of day are local clock hours (the site's standard time, no daylight saving).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/base/types.h"
#include "common/scene/scene.h"

namespace ca {

// ---- Calendar --------------------------------------------------------------------------

struct LocalDate {
  int year = 2000;
  int month = 1;  // 1..12
  int day = 1;    // 1..days_in_month
};

struct LocalTime {
  int hour = 12;      // 0..23
  int minute = 0;     // 0..59
  double second = 0;  // [0, 60)
  double hours() const { return hour + minute / 60.0 + second / 3600.0; }
};

// Proleptic Gregorian calendar.
bool is_leap_year(int year);
int days_in_month(int year, int month);
int day_of_year(const LocalDate& date);  // 1 on January 1st

// "YYYY-MM-DD", range-checked (month 1..12, day valid for the month, leap years included).
// Throws InputError naming the text and what is wrong.
LocalDate parse_date(const std::string& text);
// "HH:MM" or "HH:MM:SS" (seconds may have a fraction, "HH:MM:SS.s"); hour 0..23,
// minute 0..59, second [0, 60). Throws InputError.
LocalTime parse_time(const std::string& text);
// Local hours (any value; wrapped into [0, 24)) as "HH:MM:SS", rounded to the second.
std::string format_time_of_day(double local_hours);

// ---- Observer ----------------------------------------------------------------------------

// ΔT = TT − UT1 = 32.184 s + (TAI − UTC) − (UT1 − UTC). With TAI − UTC = 37 s (since
// 2017-01-01) and UT1 − UTC within ±0.2 s in 2020–2025 (IERS Bulletin A), ΔT ≈ 69.2 s.
// Its error hardly matters here: ΔT only moves the ephemeris time, and 1 s of error shifts
// the sun by ~1e-5°. Pass the value of the year for historical or far-future dates.
inline constexpr double kDefaultDeltaT = 69.2;
// A plausible annual mean; refraction scales with 283/(273 + T), so 10 K change it by ~4%
// (≤ 0.02° at the horizon, far less above it).
inline constexpr double kDefaultTemperatureC = 11.0;

// Where the sun is observed from, with the atmosphere that bends its light.
struct SolarObserver {
  double latitude_deg = 0;                      // north positive, -90..90
  double longitude_deg = 0;                     // east positive, -180..180
  double timezone_h = 0;                        // hours east of UTC, -18..18
  double elevation_m = 0;                       // above sea level
  double pressure_mbar = 1013.25;               // annual mean local pressure, 0..5000 (refraction)
  double temperature_c = kDefaultTemperatureC;  // annual mean, -273..6000 (refraction)
  double delta_t_s = kDefaultDeltaT;            // TT − UT1, -8000..8000
};

// Standard-atmosphere pressure at an elevation (ISO 2533 / US Standard Atmosphere 1976,
// troposphere: T0 = 288.15 K, lapse 6.5 K/km):  p = 1013.25 mbar · (1 − 2.25577e-5·h)^5.25588.
// Valid 0..11 km (used below sea level too); 0 where the formula goes negative.
double standard_pressure_mbar(double elevation_m);

// The observer at a scene's site: pressure from its elevation, kDefaultTemperatureC,
// kDefaultDeltaT. Override the fields afterwards where better values are known.
SolarObserver solar_observer(const Site& site);

// ---- Position ----------------------------------------------------------------------------

struct SolarPosition {
  double zenith_deg = 0;            // topocentric, with refraction
  double azimuth_deg = 0;           // topocentric, from north towards east, [0, 360)
  double altitude_deg = 0;          // 90 − zenith_deg (refraction included)
  double true_altitude_deg = 0;     // without refraction
  double declination_deg = 0;       // topocentric
  double right_ascension_deg = 0;   // topocentric, [0, 360)
  double hour_angle_deg = 0;        // topocentric, (−180, 180], negative before transit
  double equation_of_time_min = 0;  // apparent − mean solar time
  double earth_sun_distance_au = 1;

  // Unit vector towards the sun in the world frame (x east, y north, z up).
  Vec3 direction() const;
};

// The SPA for a local date and local clock hours since its midnight (values outside 0..24
// reach into the neighbouring days, as sun_path needs). Throws InputError for values
// outside the SPA's ranges (year -2000..6000 and the SolarObserver ranges).
SolarPosition solar_position(const SolarObserver& observer, const LocalDate& date,
                             double local_hours);
SolarPosition solar_position(const SolarObserver& observer, const LocalDate& date,
                             const LocalTime& time);
// With solar_observer(site)'s defaults.
SolarPosition solar_position(const Site& site, const LocalDate& date, const LocalTime& time);

// ---- Rise, transit, set ------------------------------------------------------------------

enum class DayKind {
  Normal,      // the sun rises and sets
  PolarDay,    // the sun stays above the horizon all day
  PolarNight,  // the sun stays below the horizon all day
};
const char* to_string(DayKind kind);

// Apparent sunrise and sunset: the sun's centre at −0.8333° unrefracted (standard refraction
// plus its radius) on a level horizon, as in SPA appendix A.2.
struct SunTimes {
  DayKind kind = DayKind::Normal;
  double transit_h = 12;            // local hours; exists even in polar night
  std::optional<double> sunrise_h;  // local hours; none unless kind == Normal
  std::optional<double> sunset_h;   // local hours; none unless kind == Normal
};

// The events of the local date: its solar transit, the rise before it and the set after it
// (A.2 with the day starting at local midnight). Local hours, within [0, 24) except where a
// rise or set crosses local midnight (then below 0 or from 24 on, so the order is kept).
SunTimes sun_times(const SolarObserver& observer, const LocalDate& date);

// A.2 exactly as published, for comparison with NREL's numbers: the events of the UTC day
// starting at 0 UT of `date`, each wrapped into [0, 24) local. An event that falls past UTC
// midnight in local terms comes from the neighbouring day: in the paper's own example
// (Golden, UTC−7, 2003-10-17) its sunset 17:20:19 is that of the 16th; the 17th's is
// 17:18:52.
SunTimes sun_times_spa_utc_day(const SolarObserver& observer, const LocalDate& date);

// ---- Path --------------------------------------------------------------------------------

struct SunPathPoint {
  double local_hours = 0;  // below 0 or above 24 where an event crosses local midnight
  SolarPosition position;
};

// The sun's track over a local date, for drawing: sunrise, every multiple of step_minutes
// after it, sunset. Polar day: 00:00 to 24:00 inclusive. Polar night: empty.
// step_minutes in (0, 1440]; throws InputError otherwise.
std::vector<SunPathPoint> sun_path(const SolarObserver& observer, const LocalDate& date,
                                   double step_minutes = 10);

// ---- Light -------------------------------------------------------------------------------

// Extraterrestrial solar illuminance at mean distance: 133.8 klx (the value used by CIE 110
// and ISO 15469 / CIE S 011; Darula, Kittler & Gueymard, Solar Energy 79 (2005) 559–565,
// propose 133.334 klx, 0.35% less).
inline constexpr double kSolarIlluminanceConstantLx = 133.8e3;

// Clear-sky luminous turbidity factor T_v (CIE S 017, 17-29-108: the optical thickness of
// the real atmosphere over that of the clean dry one, for visible light). Navvab et al.
// (1984) measured ≈ 1 + 21.6·β (β: Ångström turbidity): ~2 very clear, ~3 clear,
// 4–6 hazy or urban.
inline constexpr double kDefaultLuminousTurbidity = 3.0;

// Earth–Sun distance correction 1/R² from the day of the year: first-order term of the
// orbit, 1 + 2e·cos(2π(n − 3)/365.25) with eccentricity e = 0.0167 and perihelion on
// January 3rd (error < 0.1%). solar_position() gives R itself.
double earth_orbit_factor(int day_of_year);

// Direct normal illuminance of the clear-sky sun, lux (M. Navvab, M. Karayel, E. Ne'eman,
// S. Selkowitz, "Analysis of atmospheric turbidity for daylight calculations", Energy and
// Buildings 6 (1984) 293–303; also Tregenza & Sharples, IEA SHC Task 21 daylight algorithm
// 1.24):
//   E_vn = E_v0 / R² · exp(−a_v · T_v · m),   a_v = 1 / (9.9 + 0.043·m),
// with m the Kasten–Young (Applied Optics 28 (1989) 4735) relative air mass for the apparent
// altitude γ, m = 1 / (sin γ + 0.50572·(γ + 6.07995°)^−1.6364), scaled by p / 1013.25 for the
// site's pressure. Valid for cloudless skies; below ~5° altitude (m > 10) it extrapolates.
// Zero with the sun at or below the horizon.
double sun_normal_illuminance_lx(double apparent_altitude_deg,
                                 double turbidity = kDefaultLuminousTurbidity,
                                 double earth_orbit = 1.0, double pressure_mbar = 1013.25);
// The same for a computed position and its observer (R and pressure from them).
double sun_normal_illuminance_lx(const SolarPosition& position, const SolarObserver& observer,
                                 double turbidity = kDefaultLuminousTurbidity);

// Correlated colour temperature of direct sunlight, kelvin. Derived (not fitted): the
// extraterrestrial sun as a 5800 K Planckian radiator in Wien's approximation, attenuated
// by Rayleigh extinction (∝ λ⁻⁴, optical depth a_v at 555 nm, the model above with T_v = 1)
// and aerosol extinction (Ångström exponent 1.3, optical depth a_v·(T_v − 1)); the log-slope
// of the product at 555 nm is again a Wien spectrum with
//   1/T = 1/5800 K + m·λ₀/c₂ · (4·a_v + 1.3·a_v·(T_v − 1)),  λ₀ = 555 nm, c₂ = 1.4388e-2 m·K.
// For T_v = 3: 5050 K at the zenith, 4480 K at 30°, 2350 K at 5°, 1580 K at 2°. An
// appearance model for the colour of sunlight (a trend, not validated against measured
// spectra), not colorimetry. Clamped to ≥ 1000 K; below the horizon the horizon value.
double sun_cct_k(double apparent_altitude_deg, double turbidity = kDefaultLuminousTurbidity,
                 double pressure_mbar = 1013.25);

}  // namespace ca
