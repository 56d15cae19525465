#include "common/light/photometry.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <optional>

#include "common/base/error.h"
#include "common/base/messages.h"
#include "common/file/text_file.h"

namespace ca {

namespace {

constexpr double kAngleTolerance = 1e-6;  // degrees

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::optional<double> to_number(std::string_view s) {
  // from_chars does not take a leading '+'.
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// The lines of a text, without their line ends (LF or CRLF).
std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  while (!text.empty()) {
    const std::size_t end = text.find('\n');
    std::string_view line = text.substr(0, end);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
  return lines;
}

// Numbers separated by blanks or commas over several lines, each with its line.
class NumberStream {
 public:
  NumberStream(std::vector<std::string_view> lines, std::size_t first_line, std::string source)
      : lines_(std::move(lines)), line_(first_line), source_(std::move(source)) {}

  double next(const std::string& what) {
    while (true) {
      if (line_ >= lines_.size())
        throw InputError(FileLoc{source_, static_cast<int>(lines_.size())},
                         "the file ends before " + what);
      std::string_view rest = lines_[line_].substr(column_);
      const std::size_t start = rest.find_first_not_of(" \t,");
      if (start == std::string_view::npos) {
        ++line_;
        column_ = 0;
        continue;
      }
      rest.remove_prefix(start);
      const std::size_t len = std::min(rest.find_first_of(" \t,"), rest.size());
      const std::string_view token = rest.substr(0, len);
      column_ = lines_[line_].size() - rest.size() + len;
      const std::optional<double> v = to_number(token);
      if (!v) fail(what + " must be a number, got " + quote(std::string(token)));
      return *v;
    }
  }
  int next_count(const std::string& what, int lo, int hi) {
    const double v = next(what);
    if (v != std::floor(v) || v < lo || v > hi)
      fail(what + " must be a whole number in " + std::to_string(lo) + ".." + std::to_string(hi) +
           ", got " + format_number(v));
    return static_cast<int>(v);
  }
  std::vector<double> next_list(std::size_t n, const std::string& what) {
    std::vector<double> out(n);
    for (std::size_t k = 0; k < n; ++k) out[k] = next(what + " " + std::to_string(k + 1));
    return out;
  }
  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(FileLoc{source_, static_cast<int>(line_ + 1)}, message);
  }
  // Whether anything but blanks is left.
  bool at_end() {
    for (; line_ < lines_.size(); ++line_, column_ = 0)
      if (lines_[line_].substr(column_).find_first_not_of(" \t,\x1a") != std::string_view::npos)
        return false;
    return true;
  }

 private:
  std::vector<std::string_view> lines_;
  std::size_t line_ = 0, column_ = 0;
  std::string source_;
};

bool near(double a, double b) { return std::abs(a - b) <= kAngleTolerance; }

// The midpoint rule on a 0.25° grid: within 1e-5 of the bilinear table's integral.
double integrate_flux(const Photometry& p) {
  constexpr int kGamma = 720, kC = 720;
  double sum = 0;
  for (int i = 0; i < kC; ++i) {
    const double c = (i + 0.5) * 360.0 / kC;
    double ring = 0;
    for (int j = 0; j < kGamma; ++j) {
      const double g0 = j * 180.0 / kGamma, g1 = (j + 1) * 180.0 / kGamma;
      const double gm = 0.5 * (g0 + g1);
      // ∫ sin γ dγ over the step times the midpoint intensity.
      ring += p.intensity_cd(c, gm) * (std::cos(g0 * kDegree) - std::cos(g1 * kDegree));
    }
    sum += ring;
  }
  return sum * (2 * kPi / kC);
}

}  // namespace

Photometry::Photometry(std::vector<double> c_planes_deg, std::vector<double> gammas_deg,
                       std::vector<double> intensity_cd, Symmetry symmetry,
                       const std::string& source)
    : c_(std::move(c_planes_deg)),
      gamma_(std::move(gammas_deg)),
      cd_(std::move(intensity_cd)),
      symmetry_(symmetry),
      source_(source) {
  auto fail = [&](const std::string& m) { throw InputError(FileLoc{source, 0}, m); };
  if (gamma_.size() < 2)
    fail("at least 2 vertical (γ) angles are needed, got " + std::to_string(gamma_.size()));
  if (c_.empty()) fail("no horizontal (C) angle");
  if (cd_.size() != c_.size() * gamma_.size())
    fail("the intensity table does not match its angles");
  for (std::size_t k = 0; k < gamma_.size(); ++k) {
    if (gamma_[k] < -kAngleTolerance || gamma_[k] > 180 + kAngleTolerance)
      fail("vertical angle " + format_number(gamma_[k]) + " is outside 0..180°");
    if (k > 0 && !(gamma_[k] > gamma_[k - 1]))
      fail("vertical angles must increase: " + format_number(gamma_[k - 1]) + " then " +
           format_number(gamma_[k]));
  }
  for (std::size_t k = 1; k < c_.size(); ++k)
    if (!(c_[k] > c_[k - 1]))
      fail("horizontal angles must increase: " + format_number(c_[k - 1]) + " then " +
           format_number(c_[k]));
  const double first = c_.front(), last = c_.back();
  auto expect_range = [&](double lo, double hi, const char* what) {
    if (!near(first, lo) || !near(last, hi))
      fail(std::string("horizontal angles of a luminaire ") + what + " must run from " +
           format_number(lo) + " to " + format_number(hi) + "°, got " + format_number(first) +
           " to " + format_number(last));
  };
  switch (symmetry_) {
    case Symmetry::Rotational:
      if (c_.size() != 1) fail("a rotationally symmetric luminaire has one C plane");
      break;
    case Symmetry::Quadrants:
      expect_range(0, 90, "symmetric in quadrants");
      break;
    case Symmetry::AboutC0C180:
      expect_range(0, 180, "symmetric about C0–C180");
      break;
    case Symmetry::AboutC90C270:
      expect_range(90, 270, "symmetric about C90–C270");
      break;
    case Symmetry::None:
      if (!near(first, 0))
        fail("horizontal angles of a luminaire without symmetry must start at 0°, got " +
             format_number(first));
      if (last >= 360 - kAngleTolerance)
        fail(
            "horizontal angles of a luminaire without symmetry must stay below 360° (C360 is "
            "C0), got " +
            format_number(last));
      break;
  }
  for (const double v : cd_)
    if (!(v >= 0) || !std::isfinite(v))
      fail("intensity " + format_number(v) + " cd is not 0 or more");
  max_cd_ = *std::max_element(cd_.begin(), cd_.end());
  flux_lm_ = integrate_flux(*this);
}

// The stored planes around azimuth c (after the symmetry's fold) and the weight of `hi`.
double Photometry::plane(double c_deg, std::size_t* lo, std::size_t* hi) const {
  double c = std::fmod(c_deg, 360.0);
  if (c < 0) c += 360;
  switch (symmetry_) {
    case Symmetry::Rotational:
      *lo = *hi = 0;
      return 0;
    case Symmetry::Quadrants:
      if (c > 180) c = 360 - c;
      if (c > 90) c = 180 - c;
      break;
    case Symmetry::AboutC0C180:
      if (c > 180) c = 360 - c;
      break;
    case Symmetry::AboutC90C270:
      if (c < 90) c = 180 - c;
      if (c > 270) c = 540 - c;
      break;
    case Symmetry::None:
      if (c >= c_.back()) {  // between the last plane and 360° = the first
        *lo = c_.size() - 1;
        *hi = 0;
        const double span = 360 - c_.back();
        return span > 0 ? (c - c_.back()) / span : 0;
      }
      break;
  }
  const auto it = std::upper_bound(c_.begin(), c_.end(), c);
  if (it == c_.begin()) {
    *lo = *hi = 0;
    return 0;
  }
  if (it == c_.end()) {
    *lo = *hi = c_.size() - 1;
    return 0;
  }
  *hi = static_cast<std::size_t>(it - c_.begin());
  *lo = *hi - 1;
  return (c - c_[*lo]) / (c_[*hi] - c_[*lo]);
}

double Photometry::along(std::size_t p, double g) const {
  if (g < gamma_.front() - kAngleTolerance || g > gamma_.back() + kAngleTolerance) return 0;
  const double* row = cd_.data() + p * gamma_.size();
  const auto it = std::upper_bound(gamma_.begin(), gamma_.end(), g);
  if (it == gamma_.begin()) return row[0];
  if (it == gamma_.end()) return row[gamma_.size() - 1];
  const std::size_t hi = static_cast<std::size_t>(it - gamma_.begin()), lo = hi - 1;
  const double t = (g - gamma_[lo]) / (gamma_[hi] - gamma_[lo]);
  return row[lo] * (1 - t) + row[hi] * t;
}

double Photometry::intensity_cd(double c_deg, double gamma_deg) const {
  std::size_t lo = 0, hi = 0;
  const double t = plane(c_deg, &lo, &hi);
  const double a = along(lo, gamma_deg);
  return t > 0 ? a * (1 - t) + along(hi, gamma_deg) * t : a;
}

Photometry Photometry::read(const std::filesystem::path& file) {
  std::string reason;
  const std::optional<std::string> text = read_text_file(file, &reason);
  if (!text)
    throw InputError(FileLoc{file.string(), 0}, "cannot read the photometry file: " + reason);
  const std::string ext = lower(file.extension().string());
  if (ext == ".ies") return parse_ies(*text, file.string());
  if (ext == ".ldt") return parse_eulumdat(*text, file.string());
  throw InputError(FileLoc{file.string(), 0},
                   "a photometry file must be IES LM-63 (.ies) or EULUMDAT (.ldt), got " +
                       quote(file.extension().string()));
}

Photometry Photometry::parse_ies(std::string_view text, const std::string& source) {
  const std::vector<std::string_view> lines = split_lines(text);
  // Keywords up to TILT=, which ends the header.
  std::size_t tilt = 0;
  while (tilt < lines.size() && lower(std::string(lines[tilt])).rfind("tilt", 0) != 0) ++tilt;
  if (tilt == lines.size())
    throw InputError(FileLoc{source, static_cast<int>(lines.size())},
                     "no TILT= line: not an IES LM-63 file");
  std::string value(lines[tilt].substr(lines[tilt].find('=') == std::string_view::npos
                                           ? lines[tilt].size()
                                           : lines[tilt].find('=') + 1));
  value.erase(0, value.find_first_not_of(" \t"));
  value.erase(value.find_last_not_of(" \t") + 1);
  if (lower(value) != "none")
    throw InputError(FileLoc{source, static_cast<int>(tilt + 1)},
                     "TILT=" + value +
                         " is not supported: only TILT=NONE (lamp output independent of the "
                         "luminaire's tilt)");
  NumberStream in(lines, tilt + 1, source);
  const int lamps = in.next_count("the number of lamps", 1, 1000);
  const double lumens = in.next("the lumens per lamp");
  const double multiplier = in.next("the candela multiplier");
  if (!(multiplier > 0))
    in.fail("the candela multiplier must be above 0, got " + format_number(multiplier));
  if (!(lumens > 0) && lumens != -1)
    in.fail("the lumens per lamp must be above 0, or -1 for absolute photometry, got " +
            format_number(lumens));
  const int n_gamma = in.next_count("the number of vertical angles", 2, 100000);
  const int n_c = in.next_count("the number of horizontal angles", 1, 100000);
  const int type = in.next_count("the photometric type", 1, 3);
  if (type != 1)
    in.fail(std::string("photometric type ") + (type == 2 ? "B" : "A") +
            " is not supported: only type C (1), that of interior luminaires");
  in.next_count("the units type", 1, 2);  // feet or metres: only the luminous opening's size
  for (const char* what : {"the width", "the length", "the height"}) in.next(what);
  const double ballast = in.next("the ballast factor");
  if (!(ballast > 0)) in.fail("the ballast factor must be above 0, got " + format_number(ballast));
  in.next("the ballast-lamp photometric factor");
  in.next("the input watts");
  std::vector<double> gammas = in.next_list(n_gamma, "vertical angle");
  std::vector<double> cs = in.next_list(n_c, "horizontal angle");
  std::vector<double> cd(static_cast<std::size_t>(n_gamma) * n_c);
  for (int c = 0; c < n_c; ++c)
    for (int g = 0; g < n_gamma; ++g) {
      const double v = in.next("the candela value " + std::to_string(g + 1) +
                               " of horizontal angle " + format_number(cs[c]));
      if (!(v >= 0)) in.fail("candela value " + format_number(v) + " is negative");
      cd[static_cast<std::size_t>(c) * n_gamma + g] = v * multiplier * ballast;
    }
  if (!in.at_end()) in.fail("more values than the header announces");
  const double last = cs.back();
  Symmetry symmetry = Symmetry::None;
  if (n_c == 1)
    symmetry = Symmetry::Rotational;
  else if (near(cs.front(), 90) && near(last, 270))
    symmetry = Symmetry::AboutC90C270;
  else if (near(last, 90))
    symmetry = Symmetry::Quadrants;
  else if (near(last, 180))
    symmetry = Symmetry::AboutC0C180;
  else if (!(last > 180))
    in.fail(
        "the last horizontal angle must be 0, 90, 180 or 360° (or the angles run from 90 "
        "to 270°), got " +
        format_number(last));
  // A full table may repeat C0 as C360: drop the copy.
  if (symmetry == Symmetry::None && near(last, 360) && n_c > 1) {
    cs.pop_back();
    cd.resize(cd.size() - n_gamma);
  }
  Photometry p(std::move(cs), std::move(gammas), std::move(cd), symmetry, source);
  if (lumens > 0) p.stated_flux_lm_ = lamps * lumens * ballast;
  return p;
}

Photometry Photometry::parse_eulumdat(std::string_view text, const std::string& source) {
  const std::vector<std::string_view> lines = split_lines(text);
  // One value a line; a decimal comma is read as a point.
  auto number_at = [&](std::size_t line, const std::string& what) {
    if (line >= lines.size())
      throw InputError(FileLoc{source, static_cast<int>(lines.size())},
                       "the file ends before " + what + " (line " + std::to_string(line + 1) + ")");
    std::string s(lines[line]);
    s.erase(0, s.find_first_not_of(" \t"));
    s.erase(s.find_last_not_of(" \t") + 1);
    std::replace(s.begin(), s.end(), ',', '.');
    const std::optional<double> v = to_number(s);
    if (!v)
      throw InputError(FileLoc{source, static_cast<int>(line + 1)},
                       what + " must be a number, got " + quote(s));
    return *v;
  };
  auto count_at = [&](std::size_t line, const std::string& what, int lo, int hi) {
    const double v = number_at(line, what);
    if (v != std::floor(v) || v < lo || v > hi)
      throw InputError(FileLoc{source, static_cast<int>(line + 1)},
                       what + " must be a whole number in " + std::to_string(lo) + ".." +
                           std::to_string(hi) + ", got " + format_number(v));
    return static_cast<int>(v);
  };
  // Lines 1..25 (0-based 0..24), then the lamp sets.
  const int isym = count_at(2, "the symmetry indicator Isym", 0, 4);
  const int mc = count_at(3, "the number of C planes Mc", 1, 3600);
  const int ng = count_at(5, "the number of intensities per C plane Ng", 2, 18001);
  const double lorl = number_at(22, "the light output ratio LORL (%)");
  const double conversion = number_at(23, "the conversion factor for intensities");
  if (!(conversion > 0))
    throw InputError(FileLoc{source, 24},
                     "the conversion factor must be above 0, got " + format_number(conversion));
  const int sets = count_at(25, "the number of lamp sets", 1, 20);
  const std::size_t flux_line = 26 + 2 * sets;  // 26a: lamps (n lines), 26b: types, 26c: flux
  const double lamp_flux = number_at(flux_line, "the lamps' total flux (lm) of the first set");
  if (!(lamp_flux > 0))
    throw InputError(FileLoc{source, static_cast<int>(flux_line + 1)},
                     "the lamps' total flux must be above 0 lm, got " + format_number(lamp_flux));
  const std::size_t c_line = 26 + 6 * sets + 10;  // after 26a–f and the 10 direct ratios
  std::vector<double> all_c(mc), gammas(ng);
  for (int k = 0; k < mc; ++k) all_c[k] = number_at(c_line + k, "C angle " + std::to_string(k + 1));
  for (int k = 0; k < ng; ++k)
    gammas[k] = number_at(c_line + mc + k, "γ angle " + std::to_string(k + 1));
  // The planes the symmetry keeps: first index into all_c and how many.
  int first = 0, kept = mc;
  Symmetry symmetry = Symmetry::None;
  switch (isym) {
    case 1:
      kept = 1;
      symmetry = Symmetry::Rotational;
      break;
    case 2:
      kept = mc / 2 + 1;
      symmetry = Symmetry::AboutC0C180;
      break;
    case 3:
      first = mc / 4;
      kept = mc / 2 + 1;
      symmetry = Symmetry::AboutC90C270;
      break;
    case 4:
      kept = mc / 4 + 1;
      symmetry = Symmetry::Quadrants;
      break;
    default:
      break;
  }
  if (first + kept > mc)
    throw InputError(FileLoc{source, 4}, "Mc " + std::to_string(mc) +
                                             " is too small for symmetry " + std::to_string(isym));
  const std::size_t data_line = c_line + mc + ng;
  std::vector<double> cs(all_c.begin() + first, all_c.begin() + first + kept);
  std::vector<double> cd(static_cast<std::size_t>(kept) * ng);
  const double scale = conversion * lamp_flux / 1000;  // the table is in cd per 1000 lm
  for (std::size_t k = 0; k < cd.size(); ++k) {
    const double v = number_at(data_line + k, "intensity " + std::to_string(k + 1));
    if (!(v >= 0))
      throw InputError(FileLoc{source, static_cast<int>(data_line + k + 1)},
                       "intensity " + format_number(v) + " cd/klm is negative");
    cd[k] = v * scale;
  }
  for (std::size_t k = data_line + cd.size(); k < lines.size(); ++k)
    if (lines[k].find_first_not_of(" \t\x1a") != std::string_view::npos)
      throw InputError(FileLoc{source, static_cast<int>(k + 1)},
                       "more intensities than Mc, Ng and Isym announce");
  if (symmetry == Symmetry::Rotational) cs = {0};
  Photometry p(std::move(cs), std::move(gammas), std::move(cd), symmetry, source);
  p.stated_flux_lm_ = lorl / 100 * lamp_flux;
  return p;
}

LuminaireDistribution::LuminaireDistribution(Photometry table, const Vec3& nadir, const Vec3& c0)
    : table_(std::move(table)), nadir_(nadir) {
  CA_CHECK(std::abs(glm::length(nadir) - 1) < 1e-9);
  const Vec3 across = c0 - glm::dot(c0, nadir) * nadir;
  CA_CHECK(glm::length(across) > 1e-9);
  c0_ = glm::normalize(across);
  // C grows counter-clockwise seen from above a downward luminaire: C90 = up × C0.
  c90_ = glm::cross(-nadir_, c0_);
}

double LuminaireDistribution::relative(const Vec3& d) const {
  const double flux = table_.luminaire_flux_lm();
  if (!(flux > 0)) return 0;
  const double gamma = std::acos(std::clamp(glm::dot(d, nadir_), -1.0, 1.0)) / kDegree;
  const double c = std::atan2(glm::dot(d, c90_), glm::dot(d, c0_)) / kDegree;
  return 4 * kPi * table_.intensity_cd(c, gamma) / flux;
}

double LuminaireDistribution::max_relative() const {
  const double flux = table_.luminaire_flux_lm();
  return flux > 0 ? 4 * kPi * table_.max_intensity_cd() / flux : 0;
}

}  // namespace ca
