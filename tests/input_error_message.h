// For the tests of bad input: the message an InputError carries, or "(no error)".
#pragma once

#include <functional>
#include <string>

#include "common/base/error.h"

namespace ca::test {

inline std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace ca::test
