#include "common/file/hdr_image.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <ostream>
#include <system_error>

#include "common/base/error.h"
#include "common/file/atomic_write.h"

namespace ca {

namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string e = path.extension().string();
  std::transform(e.begin(), e.end(), e.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

void write_rgbe(const HdrImage& image, std::ostream& out) {
  out << "#?RADIANCE\n# ca-view: linear radiance, cd/m2 per channel (linear sRGB primaries)\n"
      << "EXPOSURE=179\nPRIMARIES=0.640 0.330 0.300 0.600 0.150 0.060 0.3127 0.3290\n"
      << "FORMAT=32-bit_rle_rgbe\n\n-Y " << image.height << " +X " << image.width << "\n";
  std::vector<unsigned char> row(4 * std::size_t(image.width));
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x)
      rgbe_from_float(image.pixel(x, y), &row[4 * std::size_t(x)]);
    out.write(reinterpret_cast<const char*>(row.data()), static_cast<std::streamsize>(row.size()));
  }
}

void write_exr(const HdrImage& image, const std::filesystem::path& path, const std::string& flag) {
  std::filesystem::path temp = path;
  temp += ".tmp.exr";
  try {
    Imf::Header header(image.width, image.height);
    for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
    Imf::OutputFile file(temp.c_str(), header);
    Imf::FrameBuffer frame;
    const std::size_t pixel = 3 * sizeof(float), row = pixel * std::size_t(image.width);
    char* base = reinterpret_cast<char*>(const_cast<float*>(image.rgb.data()));
    frame.insert("R", Imf::Slice(Imf::FLOAT, base, pixel, row));
    frame.insert("G", Imf::Slice(Imf::FLOAT, base + sizeof(float), pixel, row));
    frame.insert("B", Imf::Slice(Imf::FLOAT, base + 2 * sizeof(float), pixel, row));
    file.setFrameBuffer(frame);
    file.writePixels(image.height);
  } catch (const std::exception& e) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    throw InputError(flag + ": cannot write \"" + path.string() + "\": " + e.what());
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    throw InputError(flag + ": cannot write \"" + path.string() + "\": " + ec.message());
  }
}

}  // namespace

void rgbe_from_float(const float rgb[3], unsigned char rgbe[4]) {
  const float v = std::max({rgb[0], rgb[1], rgb[2]});
  if (!(v >= 1e-32f)) {
    rgbe[0] = rgbe[1] = rgbe[2] = rgbe[3] = 0;
    return;
  }
  int e = 0;
  const float scale = std::frexp(v, &e) * 256.0f / v;
  for (int c = 0; c < 3; ++c) rgbe[c] = static_cast<unsigned char>(std::max(0.0f, rgb[c]) * scale);
  rgbe[3] = static_cast<unsigned char>(e + 128);
}

void float_from_rgbe(const unsigned char rgbe[4], float rgb[3]) {
  if (rgbe[3] == 0) {
    rgb[0] = rgb[1] = rgb[2] = 0;
    return;
  }
  const float f = std::ldexp(1.0f, int(rgbe[3]) - (128 + 8));
  for (int c = 0; c < 3; ++c) rgb[c] = (float(rgbe[c]) + 0.5f) * f;
}

HdrFormat hdr_format_of(const std::filesystem::path& path, const std::string& flag) {
  const std::string e = lower_extension(path);
  if (e == ".hdr" || e == ".pic") return HdrFormat::Rgbe;
  if (e == ".exr") return HdrFormat::Exr;
  throw InputError(flag + ": \"" + path.string() +
                   "\" should end in .hdr (Radiance RGBE) or .exr (OpenEXR)");
}

void write_hdr_image(const HdrImage& image, const std::filesystem::path& path,
                     const std::string& flag) {
  CA_CHECK_EQ(image.rgb.size(), 3 * std::size_t(image.width) * image.height);
  if (hdr_format_of(path, flag) == HdrFormat::Exr) return write_exr(image, path, flag);
  try {
    write_file_atomically(path, [&](std::ostream& out) { write_rgbe(image, out); });
  } catch (const InputError& e) {
    throw InputError(flag + ": " + e.what());
  }
}

HdrImage read_rgbe(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open");
  std::string line;
  if (!std::getline(in, line) || line.rfind("#?", 0) != 0)
    throw InputError(path.string() + ": not a Radiance file");
  while (std::getline(in, line) && !line.empty()) {
    if (line.rfind("FORMAT=", 0) == 0 && line != "FORMAT=32-bit_rle_rgbe")
      throw InputError(path.string() + ": " + line + " is not 32-bit_rle_rgbe");
  }
  HdrImage image;
  std::string ys, xs;
  if (!(in >> ys >> image.height >> xs >> image.width) || ys != "-Y" || xs != "+X" ||
      image.width <= 0 || image.height <= 0)
    throw InputError(path.string() + ": expected a \"-Y H +X W\" resolution line");
  in.get();
  image.rgb.resize(3 * std::size_t(image.width) * image.height);
  std::vector<unsigned char> row(4 * std::size_t(image.width));
  for (int y = 0; y < image.height; ++y) {
    unsigned char head[4];
    if (!in.read(reinterpret_cast<char*>(head), 4)) throw InputError(path.string() + ": truncated");
    const bool rle = image.width >= 8 && image.width < 32768 && head[0] == 2 && head[1] == 2 &&
                     !(head[2] & 0x80);
    if (!rle) {
      std::copy_n(head, 4, row.begin());
      if (!in.read(reinterpret_cast<char*>(row.data() + 4),
                   static_cast<std::streamsize>(row.size() - 4)))
        throw InputError(path.string() + ": truncated");
    } else {
      if (((head[2] << 8) | head[3]) != image.width)
        throw InputError(path.string() + ": bad scanline length");
      for (int c = 0; c < 4; ++c)
        for (int x = 0; x < image.width;) {
          int n = in.get();
          if (n == EOF) throw InputError(path.string() + ": truncated");
          if (n > 128) {
            const int v = in.get();
            for (n -= 128; n-- > 0 && x < image.width; ++x)
              row[4 * std::size_t(x) + c] = static_cast<unsigned char>(v);
          } else {
            for (; n-- > 0 && x < image.width; ++x)
              row[4 * std::size_t(x) + c] = static_cast<unsigned char>(in.get());
          }
        }
      if (!in) throw InputError(path.string() + ": truncated");
    }
    for (int x = 0; x < image.width; ++x)
      float_from_rgbe(&row[4 * std::size_t(x)], &image.rgb[3 * (std::size_t(y) * image.width + x)]);
  }
  return image;
}

}  // namespace ca
