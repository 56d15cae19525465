// ICC colour management through LittleCMS 2: device profiles (displays, projectors,
// printers) and transforms from the working space, linear sRGB, to a device's encoded values.
//
// lcms reports errors through a log handler; ours (installed once, process-wide, with
// cmsSetLogErrorHandler) keeps the last message of the calling thread, and every failing
// call here throws with it. lcms2.h stays out of this header: handles are opaque.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "common/base/types.h"

namespace ca {

// ICC rendering intents (values as in the ICC specification and lcms' INTENT_*).
enum class RenderingIntent {
  kPerceptual = 0,
  kRelativeColorimetric = 1,
  kSaturation = 2,
  kAbsoluteColorimetric = 3,
};

// Device colour spaces a transform can write.
enum class DeviceSpace { kGray, kRgb, kCmyk };

// A loaded ICC profile. Move-only; closes the lcms handle on destruction.
class IccProfile {
 public:
  // Throws InputError naming the file when it is missing or not a valid ICC profile.
  static IccProfile from_file(const std::filesystem::path& file);
  // `name` is used in error messages (a file name, "embedded profile", ...).
  static IccProfile from_memory(std::span<const std::uint8_t> bytes, const std::string& name);
  // lcms' built-in sRGB profile (IEC 61966-2-1 primaries, white and transfer curve).
  static IccProfile srgb();
  // sRGB primaries and white with a linear (gamma 1) curve: the working space as a profile.
  static IccProfile linear_srgb();

  const std::string& name() const { return name_; }
  // The profile's description tag ("sRGB built-in", a monitor's model name, ...); may be empty.
  std::string description() const;
  // Throws InputError when the profile's data colour space is not gray, RGB or CMYK.
  DeviceSpace device_space() const;
  // The profile serialised as an ICC file.
  std::vector<std::uint8_t> bytes() const;

 private:
  friend class IccTransform;
  struct Closer {
    void operator()(void* h) const;
  };
  IccProfile(void* handle, std::string name) : handle_(handle), name_(std::move(name)) {}

  std::unique_ptr<void, Closer> handle_;  // cmsHPROFILE
  std::string name_;
};

// Linear sRGB (double) -> a device profile's encoded values, each channel in [0, 1]
// (CMYK as fractions, not lcms' percent). Move-only. apply() is safe to call from several
// threads at once (floating-point transforms have no cache). Input outside [0, 1] is not
// clamped here: matrix-shaper profiles pass it on unbounded (lcms continues the sRGB curve's
// linear segment below 0), LUT profiles clip; clamp first where the device needs [0, 1].
class IccTransform {
 public:
  // Throws InputError (naming the profile) when lcms cannot build the transform.
  static IccTransform from_linear_srgb(
      const IccProfile& device, RenderingIntent intent = RenderingIntent::kRelativeColorimetric,
      bool black_point_compensation = false);

  DeviceSpace device_space() const { return space_; }
  int channels() const;  // 1, 3 or 4

  // One colour; the result has channels() values.
  std::vector<double> apply(const Rgb& linear) const;
  // Many colours: `out` holds channels() values per colour, interleaved; CA_CHECKs its size.
  void apply(std::span<const Rgb> linear, std::span<double> out) const;

 private:
  struct Deleter {
    void operator()(void* h) const;
  };
  IccTransform(void* handle, DeviceSpace space) : handle_(handle), space_(space) {}

  std::unique_ptr<void, Deleter> handle_;  // cmsHTRANSFORM
  DeviceSpace space_;
};

}  // namespace ca
