#include "precompute/pathtrace/image_writer.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <ostream>
#include <sstream>

#include "common/atomic_write.h"
#include "common/error.h"

namespace ca::pathtrace {

namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string e = path.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

void write_hdr(std::ostream& out, const LinearImage& image) {
  out << "#?RADIANCE\n# ca-pathtrace: linear sRGB radiance, cd/m2 per channel\n"
      << "FORMAT=32-bit_rle_rgbe\n\n"
      << "-Y " << image.height << " +X " << image.width << "\n";
  for (const Rgb& c : image.pixels) {
    const auto b = rgbe_encode(c);
    out.write(reinterpret_cast<const char*>(b.data()), 4);
  }
}

void write_exr(std::ostream& out, const LinearImage& image) {
  Imf::Header header(image.width, image.height);
  for (const char* name : {"R", "G", "B"}) header.channels().insert(name, Imf::Channel(Imf::FLOAT));
  std::vector<float> planes[3];
  for (auto& p : planes) p.reserve(image.pixels.size());
  for (const Rgb& c : image.pixels)
    for (int k = 0; k < 3; ++k) planes[k].push_back(static_cast<float>(c[k]));
  Imf::StdOSStream stream;
  {
    Imf::OutputFile file(stream, header);
    Imf::FrameBuffer frame;
    const char* names[3] = {"R", "G", "B"};
    for (int k = 0; k < 3; ++k)
      frame.insert(names[k], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(planes[k].data()),
                                        sizeof(float), sizeof(float) * image.width));
    file.setFrameBuffer(frame);
    file.writePixels(image.height);
  }
  out << stream.str();
}

}  // namespace

void check_image_path(const std::filesystem::path& path, const char* flag) {
  const std::string e = lower_extension(path);
  if (e != ".hdr" && e != ".exr")
    throw InputError(std::string(flag) + ": \"" + path.string() +
                     "\": the extension must be .hdr (Radiance RGBE) or .exr (OpenEXR)");
}

void write_image(const std::filesystem::path& path, const LinearImage& image) {
  check_image_path(path, "--image");
  CA_CHECK_EQ(image.pixels.size(), static_cast<std::size_t>(image.width) * image.height);
  const bool exr = lower_extension(path) == ".exr";
  write_file_atomically(path, [&](std::ostream& out) {
    if (exr)
      write_exr(out, image);
    else
      write_hdr(out, image);
  });
}

std::array<unsigned char, 4> rgbe_encode(const Rgb& c) {
  const double v = std::max({c.r, c.g, c.b});
  if (!(v >= 1e-32)) return {0, 0, 0, 0};  // also NaN and negative
  int e = 0;
  const double m = std::frexp(v, &e);  // v = m · 2^e, m in [0.5, 1)
  const double scale = m * 256.0 / v;
  auto byte = [&](double x) {
    return static_cast<unsigned char>(std::clamp(x * scale, 0.0, 255.0));
  };
  return {byte(c.r), byte(c.g), byte(c.b), static_cast<unsigned char>(std::clamp(e + 128, 0, 255))};
}

Rgb rgbe_decode(const std::array<unsigned char, 4>& b) {
  if (b[3] == 0) return {};
  const double f = std::ldexp(1.0, static_cast<int>(b[3]) - (128 + 8));
  return {(b[0] + 0.5) * f, (b[1] + 0.5) * f, (b[2] + 0.5) * f};
}

LinearImage read_radiance_hdr(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open");
  std::string line;
  if (!std::getline(in, line) || line.rfind("#?", 0) != 0)
    throw InputError(path.string() + ": not a Radiance .hdr file");
  while (std::getline(in, line) && !line.empty()) {
  }
  if (!std::getline(in, line)) throw InputError(path.string() + ": no resolution line");
  LinearImage image;
  std::istringstream res(line);
  std::string y, x;
  if (!(res >> y >> image.height >> x >> image.width) || y != "-Y" || x != "+X")
    throw InputError(path.string() + ": resolution line \"" + line + "\" is not -Y H +X W");
  image.pixels.resize(static_cast<std::size_t>(image.width) * image.height);
  for (Rgb& p : image.pixels) {
    std::array<unsigned char, 4> b{};
    if (!in.read(reinterpret_cast<char*>(b.data()), 4))
      throw InputError(path.string() + ": truncated pixel data");
    p = rgbe_decode(b);
  }
  return image;
}

}  // namespace ca::pathtrace
