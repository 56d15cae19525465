// ca-sky: a CIE standard general sky's luminance at given directions, and its level.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "common/base/error.h"
#include "common/base/tool_main.h"
#include "common/light/cie_sky.h"

namespace {

void run(int type, const std::string& sun_text, const ca::SkyScale& scale,
         const std::vector<std::string>& at_texts) {
  const ca::AltitudeAzimuth sun = ca::parse_altitude_azimuth(sun_text, "--sun");
  std::vector<ca::AltitudeAzimuth> at;
  for (const std::string& text : at_texts) {
    at.push_back(ca::parse_altitude_azimuth(text, "--at"));
    if (at.back().altitude_deg < 0)
      throw ca::InputError("--at: \"" + text + "\": the sky is above the horizon (altitude 0..90)");
  }
  const ca::CieSky sky(type, sun, scale);

  std::printf("sky: type %d, %s\n", sky.type().number, sky.type().name);
  std::printf("sun: altitude %.6g deg, azimuth %.6g deg\n", sun.altitude_deg, sun.azimuth_deg);
  std::printf("diffuse horizontal illuminance: %.10g lx\n", sky.diffuse_horizontal_illuminance());
  std::printf("zenith luminance: %.10g cd/m2\n", sky.zenith_luminance());
  for (const ca::AltitudeAzimuth& a : at) {
    const ca::Vec3 w = ca::direction_from_altitude_azimuth(a);
    std::printf("at altitude %.6g deg, azimuth %.6g deg: relative %.9f, luminance %.10g cd/m2\n",
                a.altitude_deg, a.azimuth_deg, sky.relative_luminance(w), sky.luminance(w));
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "CIE standard general sky (CIE S 011 / ISO 15469): relative and absolute "
      "luminance at given directions, diffuse horizontal illuminance and zenith "
      "luminance. Angles in degrees; azimuth from north towards east."};
  int type = 0;
  std::string sun;
  double diffuse = ca::kDefaultDiffuseHorizontalIlluminance, zenith = 0;
  std::vector<std::string> at;
  app.add_option("--type", type, "CIE sky type, 1..15 (1 overcast ... 12 clear)")->required();
  app.add_option("--sun", sun, "sun position ALT,AZ (altitude -90..90, below the horizon allowed)")
      ->required();
  auto* diffuse_opt = app.add_option(
      "--diffuse-illuminance", diffuse,
      "diffuse horizontal illuminance in lx (default " +
          std::to_string(static_cast<int>(ca::kDefaultDiffuseHorizontalIlluminance)) + ")");
  auto* zenith_opt =
      app.add_option("--zenith-luminance", zenith, "zenith luminance in cd/m2 (instead of lx)");
  diffuse_opt->excludes(zenith_opt);
  app.add_option("--at", at, "direction ALT,AZ to report (altitude 0..90); repeatable");
  return ca::tool_main("ca-sky", app, argc, argv, [&] {
    run(type, sun,
        zenith_opt->count() ? ca::SkyScale::zenith_luminance(zenith)
                            : ca::SkyScale::diffuse_horizontal_illuminance(diffuse),
        at);
    return ca::kExitOk;
  });
}
