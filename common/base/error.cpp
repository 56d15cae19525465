#include "common/base/error.h"

namespace ca::detail {

void check_failed(const char* file, int line, const std::string& what) {
  throw InternalError(std::string("check failed at ") + file + ":" + std::to_string(line) + ": " +
                      what);
}

}  // namespace ca::detail
