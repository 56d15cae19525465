// The viewer's script (viewer/script.h): any bytes as a script, checked whole by
// parse_script; a script whose every line is good then runs on one headless ViewerSession over
// a small model (the furnace at draft, fuzz/corpus/model_file/furnace-draft.h5), made once.
// Lines that read or write files (screenshots, variants, cards, the projector) are checked but
// not run (the input would name the paths), and a script that asks for images over 64x64 is
// only checked, to keep each run to milliseconds. Each input starts from the first design and
// view. A bad line or command must be an InputError naming the script and its line.
#include <cstdlib>
#include <ostream>
#include <streambuf>
#include <string>
#include <string_view>

#include "common/base/error.h"
#include "common/base/flag_values.h"
#include "fuzz/fuzz_target.h"
#include "viewer/egl_context.h"
#include "viewer/script.h"
#include "viewer/session.h"

namespace {

constexpr const char* kScript = "fuzz.txt";
constexpr int kMaxImage = 64;

// Where the script's printing goes.
class NullBuffer : public std::streambuf {
  int overflow(int c) override { return c; }
};

// The bad input the target expects: an InputError naming the script and a line.
void check_names_line(const ca::InputError& e) {
  if (std::string_view(e.what()).rfind(std::string(kScript) + ":", 0) != 0) __builtin_trap();
}

struct Viewer : ca::ScriptHost {
  Viewer()
      : out(&null),
        session(CA_SOURCE_DIR "/fuzz/corpus/model_file/furnace-draft.h5", ca::EvalRequest{},
                nullptr) {
    session.stream_all();
    first_design = session.design();
    first_view = session.view();
  }
  void view_size(int* width, int* height) const override { *width = *height = 32; }
  void window_screenshot(const std::string&) override {}

  // Back to where every input starts.
  void reset() {
    session.apply(first_design);
    session.view() = first_view;
    session.selected.reset();
  }

  NullBuffer null;
  std::ostream out;
  ca::HeadlessContext context;
  ca::ViewerSession session;
  ca::DesignState first_design;
  ca::ViewState first_view;
};

bool small_images(const std::vector<ca::ScriptCommand>& commands) {
  for (const ca::ScriptCommand& c : commands) {
    if (c.words[0] != "size") continue;
    int width = 0, height = 0;
    ca::parse_size(c.words[1], &width, &height);
    if (width > kMaxImage || height > kMaxImage) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Viewer* viewer = [] {
    setenv("EGL_PLATFORM", "surfaceless", 0);
    return new Viewer;  // lives to the end of the process (the GL context with it)
  }();
  std::vector<ca::ScriptCommand> commands;
  try {
    commands =
        ca::parse_script(std::string_view(reinterpret_cast<const char*>(data), size), kScript);
  } catch (const ca::InputError& e) {
    check_names_line(e);
    return 0;
  }
  if (!small_images(commands)) return 0;
  std::vector<ca::ScriptCommand> runnable;
  for (ca::ScriptCommand& c : commands)
    if (!c.uses_files) runnable.push_back(std::move(c));
  viewer->reset();
  try {
    ca::ScriptRunner(std::move(runnable), viewer->session, *viewer, viewer->out).run_all();
  } catch (const ca::InputError& e) {
    check_names_line(e);
  }
  return 0;
}
