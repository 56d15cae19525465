// Values of the command-line flags that several tools share (ca-view, ca-pathtrace, the
// benches): an image size and a point. Each throws InputError naming the flag.
#pragma once

#include <string>

#include "common/base/types.h"

namespace ca {

// "WxH", both in 1..16384 → width, height; InputError naming --size otherwise.
void parse_size(const std::string& text, int* width, int* height);
// "X,Y,Z" in metres (finite) → Vec3; InputError naming `flag` otherwise.
Vec3 parse_point(const std::string& text, const char* flag);

}  // namespace ca
