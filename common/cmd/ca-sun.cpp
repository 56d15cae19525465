// ca-sun: the sun's position, rise, transit and set for a site, a local date and time.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include "common/base/tool_main.h"
#include "common/light/sun.h"

namespace {

void print_event(const char* label, const std::optional<double>& hours, ca::DayKind kind) {
  if (hours) {
    const char* day = *hours < 0 ? " (previous day)" : (*hours >= 24 ? " (next day)" : "");
    std::printf("%-12s%s%s\n", label, ca::format_time_of_day(*hours).c_str(), day);
  } else {
    std::printf("%-12snone (%s)\n", label, ca::to_string(kind));
  }
}

int run(const ca::SolarObserver& observer, const std::string& date_text,
        const std::string& time_text, double turbidity) {
  const ca::LocalDate date = ca::parse_date(date_text);
  const ca::LocalTime time = ca::parse_time(time_text);
  const ca::SolarPosition p = ca::solar_position(observer, date, time);
  const ca::SunTimes t = ca::sun_times(observer, date);
  std::printf("%-12s%.6f°\n", "altitude", p.altitude_deg);
  std::printf("%-12s%.6f° (from north towards east)\n", "azimuth", p.azimuth_deg);
  std::printf("%-12s%.6f°\n", "zenith", p.zenith_deg);
  std::printf("%-12s%.6f°\n", "declination", p.declination_deg);
  std::printf("%-12s%.6f°\n", "hour angle", p.hour_angle_deg);
  std::printf("%-12s%.6f min\n", "eq. of time", p.equation_of_time_min);
  print_event("sunrise", t.sunrise_h, t.kind);
  std::printf("%-12s%s\n", "transit", ca::format_time_of_day(t.transit_h).c_str());
  print_event("sunset", t.sunset_h, t.kind);
  const double illuminance = ca::sun_normal_illuminance_lx(p, observer, turbidity);
  std::printf("%-12s%.0f lx (clear sky, luminous turbidity %g)\n", "sun normal", illuminance,
              turbidity);
  if (illuminance > 0) {
    std::printf("%-12s%.0f K\n", "sun CCT",
                ca::sun_cct_k(p.altitude_deg, turbidity, observer.pressure_mbar));
  } else {
    std::printf("%-12snone (sun below the horizon)\n", "sun CCT");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Sun position (NREL SPA), sunrise, transit and sunset for a site and local time."};
  ca::SolarObserver observer;
  std::string date_text, time_text;
  std::optional<double> pressure;
  double turbidity = ca::kDefaultLuminousTurbidity;
  app.add_option("--lat", observer.latitude_deg, "latitude, degrees, north positive")->required();
  app.add_option("--lon", observer.longitude_deg, "longitude, degrees, east positive")->required();
  app.add_option("--tz", observer.timezone_h,
                 "time zone of the local clock, hours east of UTC (e.g. -7; no daylight saving)")
      ->required();
  app.add_option("--date", date_text, "local date, YYYY-MM-DD")->required();
  app.add_option("--time", time_text, "local clock time, HH:MM or HH:MM:SS")->required();
  app.add_option("--elevation", observer.elevation_m, "site elevation above sea level, metres")
      ->capture_default_str();
  app.add_option("--pressure", pressure,
                 "annual mean air pressure, mbar (default: standard atmosphere at --elevation)");
  app.add_option("--temperature", observer.temperature_c,
                 "annual mean air temperature, °C (refraction)")
      ->capture_default_str();
  app.add_option("--delta-t", observer.delta_t_s,
                 "ΔT = TT − UT1, seconds (default: the 2020s value)")
      ->capture_default_str();
  app.add_option("--turbidity", turbidity,
                 "clear-sky luminous turbidity factor for the sun's illuminance (2 very clear, "
                 "3 clear, 4-6 hazy)")
      ->capture_default_str();
  return ca::tool_main("ca-sun", app, argc, argv, [&] {
    observer.pressure_mbar =
        pressure ? *pressure : ca::standard_pressure_mbar(observer.elevation_m);
    return run(observer, date_text, time_text, turbidity);
  });
}
