#include "common/colour/icc.h"

#include <lcms2.h>

#include <mutex>
#include <system_error>

#include "common/base/error.h"

namespace ca {
namespace {

static_assert(sizeof(Rgb) == 3 * sizeof(double), "Rgb must pack as lcms' TYPE_RGB_DBL");

// lcms calls the handler from inside the failing call, on the calling thread; keeping the
// message per thread lets the wrapper throw it once the call has returned (throwing through
// lcms' C frames would not be safe).
thread_local std::string t_last_error;

void log_error(cmsContext, cmsUInt32Number, const char* text) {
  t_last_error = text != nullptr ? text : "unknown LittleCMS error";
}

// Installs the handler once and clears this thread's last message before a call.
void begin_lcms_call() {
  static std::once_flag installed;
  std::call_once(installed, [] { cmsSetLogErrorHandler(log_error); });
  t_last_error.clear();
}

std::string lcms_message(const std::string& fallback) {
  return t_last_error.empty() ? fallback : t_last_error;
}

cmsUInt32Number lcms_format(DeviceSpace space) {
  switch (space) {
    case DeviceSpace::kGray:
      return TYPE_GRAY_DBL;
    case DeviceSpace::kRgb:
      return TYPE_RGB_DBL;
    case DeviceSpace::kCmyk:
      return TYPE_CMYK_DBL;
  }
  throw InternalError("lcms_format: unknown DeviceSpace");
}

int channel_count(DeviceSpace space) {
  switch (space) {
    case DeviceSpace::kGray:
      return 1;
    case DeviceSpace::kRgb:
      return 3;
    case DeviceSpace::kCmyk:
      return 4;
  }
  throw InternalError("channel_count: unknown DeviceSpace");
}

// lcms' floating-point CMYK is in percent; everything here is a fraction.
double output_scale(DeviceSpace space) { return space == DeviceSpace::kCmyk ? 0.01 : 1.0; }

cmsCIExyYTRIPLE srgb_primaries() {
  return {{0.64, 0.33, 1.0}, {0.30, 0.60, 1.0}, {0.15, 0.06, 1.0}};
}

}  // namespace

// --- IccProfile ---

void IccProfile::Closer::operator()(void* h) const {
  if (h != nullptr) cmsCloseProfile(h);
}

IccProfile IccProfile::from_file(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw InputError(FileLoc{name}, std::filesystem::exists(file, ec)
                                        ? "cannot open ICC profile: not a regular file"
                                        : "cannot open ICC profile: no such file");
  }
  begin_lcms_call();
  cmsHPROFILE h = cmsOpenProfileFromFile(name.c_str(), "r");
  if (h == nullptr) {
    throw InputError(FileLoc{name},
                     "not a valid ICC profile: " + lcms_message("LittleCMS could not read it"));
  }
  return IccProfile(h, name);
}

IccProfile IccProfile::from_memory(std::span<const std::uint8_t> bytes, const std::string& name) {
  begin_lcms_call();
  cmsHPROFILE h = cmsOpenProfileFromMem(bytes.data(), static_cast<cmsUInt32Number>(bytes.size()));
  if (h == nullptr) {
    throw InputError(FileLoc{name},
                     "not a valid ICC profile: " + lcms_message("LittleCMS could not read it"));
  }
  return IccProfile(h, name);
}

IccProfile IccProfile::srgb() {
  begin_lcms_call();
  cmsHPROFILE h = cmsCreate_sRGBProfile();
  if (h == nullptr) throw InternalError("cmsCreate_sRGBProfile: " + lcms_message("failed"));
  return IccProfile(h, "built-in sRGB");
}

IccProfile IccProfile::linear_srgb() {
  begin_lcms_call();
  const cmsCIExyY white{0.3127, 0.3290, 1.0};
  const cmsCIExyYTRIPLE primaries = srgb_primaries();
  cmsToneCurve* linear = cmsBuildGamma(nullptr, 1.0);
  if (linear == nullptr) throw InternalError("cmsBuildGamma: " + lcms_message("failed"));
  cmsToneCurve* curves[3] = {linear, linear, linear};
  cmsHPROFILE h = cmsCreateRGBProfile(&white, &primaries, curves);
  cmsFreeToneCurve(linear);  // the profile keeps its own copies
  if (h == nullptr) throw InternalError("cmsCreateRGBProfile: " + lcms_message("failed"));
  return IccProfile(h, "built-in linear sRGB");
}

std::string IccProfile::description() const {
  const cmsUInt32Number size =
      cmsGetProfileInfoASCII(handle_.get(), cmsInfoDescription, "en", "US", nullptr, 0);
  if (size == 0) return {};
  std::string text(size, '\0');
  cmsGetProfileInfoASCII(handle_.get(), cmsInfoDescription, "en", "US", text.data(), size);
  text.resize(text.find('\0') == std::string::npos ? text.size() : text.find('\0'));
  return text;
}

DeviceSpace IccProfile::device_space() const {
  switch (cmsGetColorSpace(handle_.get())) {
    case cmsSigGrayData:
      return DeviceSpace::kGray;
    case cmsSigRgbData:
      return DeviceSpace::kRgb;
    case cmsSigCmykData:
      return DeviceSpace::kCmyk;
    default:
      throw InputError(FileLoc{name_},
                       "ICC profile's colour space is not gray, RGB or CMYK; it cannot be a "
                       "device profile here");
  }
}

std::vector<std::uint8_t> IccProfile::bytes() const {
  begin_lcms_call();
  cmsUInt32Number size = 0;
  if (!cmsSaveProfileToMem(handle_.get(), nullptr, &size)) {
    throw InternalError(name_ + ": cannot serialise ICC profile: " + lcms_message("failed"));
  }
  std::vector<std::uint8_t> out(size);
  if (!cmsSaveProfileToMem(handle_.get(), out.data(), &size)) {
    throw InternalError(name_ + ": cannot serialise ICC profile: " + lcms_message("failed"));
  }
  out.resize(size);
  return out;
}

// --- IccTransform ---

void IccTransform::Deleter::operator()(void* h) const {
  if (h != nullptr) cmsDeleteTransform(h);
}

IccTransform IccTransform::from_linear_srgb(const IccProfile& device, RenderingIntent intent,
                                            bool black_point_compensation) {
  const DeviceSpace space = device.device_space();
  const IccProfile source = IccProfile::linear_srgb();
  begin_lcms_call();
  const cmsUInt32Number flags = black_point_compensation ? cmsFLAGS_BLACKPOINTCOMPENSATION : 0;
  cmsHTRANSFORM h =
      cmsCreateTransform(source.handle_.get(), TYPE_RGB_DBL, device.handle_.get(),
                         lcms_format(space), static_cast<cmsUInt32Number>(intent), flags);
  if (h == nullptr) {
    throw InputError(FileLoc{device.name()},
                     "cannot build a colour transform to this ICC profile: " +
                         lcms_message("LittleCMS could not link the profiles"));
  }
  // The transform holds what it needs from the profiles; `source` may go now.
  return IccTransform(h, space);
}

int IccTransform::channels() const { return channel_count(space_); }

std::vector<double> IccTransform::apply(const Rgb& linear) const {
  std::vector<double> out(static_cast<std::size_t>(channels()));
  apply(std::span<const Rgb>(&linear, 1), out);
  return out;
}

void IccTransform::apply(std::span<const Rgb> linear, std::span<double> out) const {
  CA_CHECK_EQ(out.size(), linear.size() * static_cast<std::size_t>(channels()));
  if (linear.empty()) return;
  cmsDoTransform(handle_.get(), linear.data(), out.data(),
                 static_cast<cmsUInt32Number>(linear.size()));
  const double scale = output_scale(space_);
  if (scale != 1.0) {
    for (double& v : out) v *= scale;
  }
}

}  // namespace ca
