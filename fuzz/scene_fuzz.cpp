// scene.json: any bytes as the scene file, beside a small valid room.obj + room.mtl.
#include <fstream>

#include "common/base/error.h"
#include "common/scene/scene.h"
#include "fuzz/fuzz_target.h"
#include "fuzz/scratch_dir.h"

namespace {

const ca::fuzz::ScratchDir& scratch() {
  static const ca::fuzz::ScratchDir dir;
  static const bool written = [] {
    std::ofstream(dir.path() / "room.obj") << "mtllib room.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\n"
                                              "v 0 1 0\nusemtl wall\nf 1 2 3 4\n";
    std::ofstream(dir.path() / "room.mtl") << "newmtl wall\nKd 0.8 0.7 0.6\n";
    return true;
  }();
  (void)written;
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = scratch().path() / "scene.json";
  std::ofstream(file, std::ios::binary)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    ca::load_scene(file);
  } catch (const ca::InputError&) {
  }
  return 0;
}
