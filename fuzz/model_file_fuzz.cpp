// The model file reader: any bytes as a .h5 file, read whole (tables, rows, transport).
#include <cmath>
#include <fstream>

#include "common/base/error.h"
#include "common/file/model_file.h"
#include "fuzz/fuzz_target.h"
#include "fuzz/scratch_dir.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ca::fuzz::ScratchDir dir;
  const std::filesystem::path file = dir.path() / "model.h5";
  std::ofstream(file, std::ios::binary)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    const ca::Model m = ca::read_model(file);
    for (const ca::Term& t : m.equations.patches.terms)
      for (const float c : t.coefficient)
        if (!std::isfinite(c)) __builtin_trap();  // the reader lets no NaN through
  } catch (const ca::InputError&) {
  }
  return 0;
}
