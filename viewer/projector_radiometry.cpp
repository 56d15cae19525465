#include "viewer/projector_radiometry.h"

#include <algorithm>
#include <cmath>

#include "common/base/error.h"
#include "common/base/messages.h"
#include "common/colour/colour.h"

namespace ca {

namespace {

int bits_for(int n) {
  int b = 0;
  while ((1 << b) < n) ++b;
  return std::max(b, 1);
}

double median(std::vector<double> v) {
  CA_CHECK(!v.empty());
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(m), v.end());
  return v[m];
}

std::uint8_t to_byte(double v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255));
}

// The projector pixel (column, row) each camera pixel sees, from the Gray-code pairs; −1
// where the pixel is not lit by the projector, where a stripe and its inverse are too close
// to tell (< 10 % of the pixel's white − off) or the index is outside the image.
struct Decoded {
  std::vector<int> column, row;
};

int gray_to_binary(int g) {
  int b = 0;
  for (; g; g >>= 1) b ^= g;
  return b;
}

Decoded decode(const RadiometricPatterns& p, const std::vector<Capture>& captures) {
  const Capture& off = captures[0];
  const Capture& white = captures[p.levels.size()];
  const std::size_t n = off.linear.size();
  Decoded d;
  d.column.assign(n, -1);
  d.row.assign(n, -1);
  const int first = 1 + int(p.levels.size());
  // Lit: white − off at least a fifth of the brightest tenth's (pixels beyond the projected
  // area see only noise there, which would decode to random pixels).
  std::vector<double> ranges(n);
  for (std::size_t i = 0; i < n; ++i)
    ranges[i] = white.linear[i].luminance() - off.linear[i].luminance();
  std::vector<double> sorted = ranges;
  const std::size_t top = std::min(n - 1, std::size_t(0.9 * double(n)));
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(top), sorted.end());
  const double lit = 0.2 * sorted[top];
  for (std::size_t i = 0; i < n; ++i) {
    const double range = ranges[i];
    if (!(range > lit) || !(range > 0)) continue;
    auto read = [&](int start, int bits, int limit) {
      int g = 0;
      for (int b = 0; b < bits; ++b) {
        const double on = captures[std::size_t(start + 2 * b)].linear[i].luminance();
        const double inverse = captures[std::size_t(start + 2 * b + 1)].linear[i].luminance();
        if (std::abs(on - inverse) < 0.1 * range) return -1;
        g = (g << 1) | (on > inverse ? 1 : 0);
      }
      const int v = gray_to_binary(g);
      return v < limit ? v : -1;
    };
    const int column = read(first, p.column_bits, p.width);
    const int row = read(first + 2 * p.column_bits, p.row_bits, p.height);
    if (column >= 0 && row >= 0) {
      d.column[i] = column;
      d.row[i] = row;
    }
  }
  // Only pixels whose 8 neighbours are lit too: a camera pixel across the edge of the
  // projected area mixes light from outside it.
  const int w = off.width, h = off.height;
  Decoded eroded = d;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool inside = true;
      for (int dy = -1; dy <= 1 && inside; ++dy)
        for (int dx = -1; dx <= 1 && inside; ++dx) {
          const int xx = x + dx, yy = y + dy;
          inside = xx >= 0 && yy >= 0 && xx < w && yy < h &&
                   ranges[std::size_t(yy) * w + std::size_t(xx)] > lit;
        }
      if (!inside) eroded.column[std::size_t(y) * w + x] = eroded.row[std::size_t(y) * w + x] = -1;
    }
  return eroded;
}

// Unseen projector pixels take the nearest seen one in their row, else in their column.
void fill_unseen(int w, int h, const std::vector<std::uint8_t>& seen, std::vector<Rgb>* values) {
  std::vector<Rgb>& v = *values;
  std::vector<std::uint8_t> known = seen;
  for (int pass = 0; pass < 2; ++pass) {
    const int lines = pass == 0 ? h : w, length = pass == 0 ? w : h;
    for (int line = 0; line < lines; ++line) {
      auto at = [&](int k) {
        return pass == 0 ? std::size_t(line) * w + std::size_t(k)
                         : std::size_t(k) * w + std::size_t(line);
      };
      int last = -1;
      std::vector<int> nearest(std::size_t(length), -1);
      for (int k = 0; k < length; ++k) {
        if (known[at(k)]) last = k;
        nearest[std::size_t(k)] = last;
      }
      last = -1;
      for (int k = length - 1; k >= 0; --k) {
        if (known[at(k)]) last = k;
        int& best = nearest[std::size_t(k)];
        if (last >= 0 && (best < 0 || last - k < k - best)) best = last;
      }
      std::vector<std::size_t> filled;
      for (int k = 0; k < length; ++k)
        if (!known[at(k)] && nearest[std::size_t(k)] >= 0) {
          v[at(k)] = v[at(nearest[std::size_t(k)])];
          filled.push_back(at(k));
        }
      for (std::size_t i : filled) known[i] = 1;
    }
  }
}

}  // namespace

RadiometricPatterns::RadiometricPatterns(int w, int h, std::vector<double> l)
    : width(w), height(h), levels(std::move(l)), column_bits(bits_for(w)), row_bits(bits_for(h)) {
  if (levels.size() < 2 || levels.front() != 0 || levels.back() != 1 ||
      !std::is_sorted(levels.begin(), levels.end()) ||
      std::adjacent_find(levels.begin(), levels.end()) != levels.end())
    throw InputError("the flat fields' levels must rise from 0 to 1");
}

double RadiometricPatterns::input(int index, int x, int y) const {
  CA_CHECK(index >= 0 && index < count());
  if (index == 0) return 0;
  if (index <= int(levels.size())) return levels[std::size_t(index - 1)];
  int k = index - 1 - int(levels.size());
  const bool columns = k < 2 * column_bits;
  if (!columns) k -= 2 * column_bits;
  const int bits = columns ? column_bits : row_bits, bit = bits - 1 - k / 2;
  const int v = columns ? x : y;
  const int gray = v ^ (v >> 1);
  const bool on = ((gray >> bit) & 1) != 0;
  return (k % 2 == 0) == on ? 1.0 : 0.0;
}

Image RadiometricPatterns::image(int index) const {
  Image image;
  image.width = width;
  image.height = height;
  image.rgba.reserve(4 * std::size_t(width) * height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::uint8_t v = to_byte(input(index, x, y));
      image.rgba.insert(image.rgba.end(), {v, v, v, 255});
    }
  return image;
}

Capture linearise(int width, int height, const std::vector<Rgb>& values,
                  const ProjectorResponse& response) {
  CA_CHECK_EQ(values.size(), std::size_t(width) * height);
  Capture c;
  c.width = width;
  c.height = height;
  for (const Rgb& v : values) {
    Rgb l;
    for (int k = 0; k < 3; ++k) l[k] = response.light(k, std::clamp(v[k], 0.0, 1.0));
    c.linear.push_back(l);
  }
  return c;
}

ProjectorResponse RadiometryResult::response() const {
  return ProjectorResponse::table(levels, light);
}

Image RadiometryResult::surface_image() const {
  Image image;
  image.width = width;
  image.height = height;
  for (const Rgb& r : reflectance) {
    const Rgb e = srgb_encode(r);
    image.rgba.insert(image.rgba.end(), {to_byte(e.r), to_byte(e.g), to_byte(e.b), 255});
  }
  return image;
}

RadiometryResult calibrate_radiometry(const RadiometricPatterns& p,
                                      const std::vector<Capture>& captures,
                                      const std::vector<float>& full_white_lx,
                                      const ReferenceCard& card) {
  if (int(captures.size()) != p.count())
    throw InputError("radiometric calibration: " + std::to_string(captures.size()) +
                     " camera pictures for " + std::to_string(p.count()) + " patterns");
  for (const Capture& c : captures)
    if (c.width != captures[0].width || c.height != captures[0].height ||
        c.linear.size() != std::size_t(c.width) * c.height)
      throw InputError("radiometric calibration: the camera pictures differ in size");
  CA_CHECK_EQ(full_white_lx.size(), std::size_t(p.width) * p.height);
  const Decoded d = decode(p, captures);
  const std::size_t cam = captures[0].linear.size(), proj = full_white_lx.size();
  const Capture& off = captures[0];
  const Capture& white = captures[p.levels.size()];

  RadiometryResult r;
  r.levels = p.levels;
  r.width = p.width;
  r.height = p.height;
  // The response: per level and channel, the median over decoded camera pixels.
  std::size_t decoded = 0;
  for (std::size_t i = 0; i < cam; ++i) decoded += d.column[i] >= 0;
  if (decoded == 0)
    throw InputError(
        "radiometric calibration: no camera pixel decodes a projector pixel (is the "
        "projected area in the camera's view, and in focus?)");
  for (int c = 0; c < 3; ++c) {
    for (std::size_t k = 0; k < p.levels.size(); ++k) {
      std::vector<double> ratios;
      for (std::size_t i = 0; i < cam; ++i) {
        if (d.column[i] < 0) continue;
        const double range = white.linear[i][c] - off.linear[i][c];
        if (range > 0) ratios.push_back((captures[1 + k].linear[i][c] - off.linear[i][c]) / range);
      }
      r.light[c].push_back(ratios.empty() ? p.levels[k] : median(ratios));
    }
    // Noise must not make the table fall; it ends at 1 by construction.
    r.light[c].front() = std::max(0.0, r.light[c].front());
    for (std::size_t k = 1; k < r.light[c].size(); ++k)
      r.light[c][k] = std::max(r.light[c][k], r.light[c][k - 1]);
    r.light[c].back() = 1;
  }

  // The reflectance: white − off per projector pixel (the mean of its camera pixels), over E.
  std::vector<Rgb> sum(proj, Rgb(0, 0, 0));
  std::vector<int> count(proj, 0);
  for (std::size_t i = 0; i < cam; ++i) {
    if (d.column[i] < 0) continue;
    const std::size_t j = std::size_t(d.row[i]) * p.width + std::size_t(d.column[i]);
    sum[j] += white.linear[i] - off.linear[i];
    ++count[j];
  }
  r.seen.assign(proj, 0);
  r.reflectance.assign(proj, Rgb(0, 0, 0));
  std::size_t seen = 0;
  for (std::size_t j = 0; j < proj; ++j)
    if (count[j] > 0 && full_white_lx[j] > 0) {
      r.seen[j] = 1;
      ++seen;
      r.reflectance[j] = sum[j] / (double(count[j]) * full_white_lx[j]);
    }
  r.seen_fraction = double(seen) / double(proj);
  std::array<std::vector<double>, 3> on_card;
  for (int y = card.y0; y <= card.y1; ++y)
    for (int x = card.x0; x <= card.x1; ++x) {
      if (x < 0 || y < 0 || x >= p.width || y >= p.height) continue;
      const std::size_t j = std::size_t(y) * p.width + std::size_t(x);
      if (!r.seen[j]) continue;
      for (int c = 0; c < 3; ++c) on_card[c].push_back(r.reflectance[j][c]);
    }
  if (on_card[0].empty())
    throw InputError("radiometric calibration: the camera sees no pixel of the reference card (" +
                     std::to_string(card.x0) + ", " + std::to_string(card.y0) + ")–(" +
                     std::to_string(card.x1) + ", " + std::to_string(card.y1) + ")");
  Rgb gain;
  for (int c = 0; c < 3; ++c) gain[c] = card.reflectance[c] / median(on_card[c]);
  for (std::size_t j = 0; j < proj; ++j)
    for (int c = 0; c < 3; ++c)
      r.reflectance[j][c] = std::clamp(r.reflectance[j][c] * gain[c], 0.0, 1.0);
  fill_unseen(p.width, p.height, r.seen, &r.reflectance);
  return r;
}

}  // namespace ca
