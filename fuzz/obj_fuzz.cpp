// OBJ (and the MTL files it names, none here): any text is parsed or refused.
#include <string_view>

#include "common/base/error.h"
#include "common/scene/obj_reader.h"
#include "fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    ca::read_obj("/nonexistent-ca-fuzz/room.obj", text);
  } catch (const ca::InputError&) {
  }
  return 0;
}
