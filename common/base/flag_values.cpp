#include "common/base/flag_values.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "common/base/error.h"

namespace ca {

void parse_size(const std::string& text, int* width, int* height) {
  const std::size_t x = text.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument("");
    std::size_t a = 0, b = 0;
    *width = std::stoi(text.substr(0, x), &a);
    *height = std::stoi(text.substr(x + 1), &b);
    if (a != x || b != text.size() - x - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw InputError("--size: expected WxH (e.g. 1280x800), got \"" + text + "\"");
  }
  if (*width < 1 || *height < 1 || *width > 16384 || *height > 16384)
    throw InputError("--size: width and height must lie in 1..16384, got \"" + text + "\"");
}

Vec3 parse_point(const std::string& text, const char* flag) {
  std::stringstream s(text);
  Vec3 p;
  char c1 = 0, c2 = 0;
  if (!(s >> p.x >> c1 >> p.y >> c2 >> p.z) || c1 != ',' || c2 != ',' || !s.eof() ||
      !std::isfinite(p.x + p.y + p.z))
    throw InputError(std::string(flag) + ": expected X,Y,Z (world metres), got \"" + text + "\"");
  return p;
}

}  // namespace ca
