// The designer's window (docs/viewer.md): GLFW + Dear ImGui over
// a ViewerSession. Usable while the file streams in; materials, daylight, views, variants
// and readouts in panels; click to select a surface; orbit and walk cameras; undo and redo.
// A script (--script) runs one command per frame in the window, so tests can drive it.
#pragma once

#include <iosfwd>
#include <string>

#include "common/evaluation/eval_request.h"
#include "viewer/projector.h"
#include "viewer/session.h"

namespace ca {

struct WindowOptions {
  std::string file;
  EvalRequest eval;
  std::string script;  // optional
  int width = 1600, height = 900;
  bool debug = false;  // a debug GL context, messages into the checks
  EvaluatorChoice evaluator = EvaluatorChoice::Auto;
  bool grid_planes = false;     // start with the grids' false-colour planes shown
  double grid_target_lx = 300;  // the grids' target illuminance
  // The on-site projector output: a second, full-screen window on monitor
  // `projector_monitor` showing the compensated image of the current design
  // (docs/projector.md); none without a calibration.
  std::string projector_calibration, projector_surface;
  ProjectorSettings projector_settings;
  int projector_monitor = -1;
  // Click-to-calibrate (viewer/calibration_session.h, docs/projector.md "Calibrating in the
  // window"): the projector on `projector_monitor` shows a cross-hair; the solved calibration
  // is written to `calibrate_out`, the clicked points to `calibrate_points_out` (optional).
  std::string calibrate_out, calibrate_points_out;
  int calibrate_width = 0, calibrate_height = 0;  // the projector's pixels; 0: the monitor's
  double calibrate_flux_lm = 0;                   // its light output, for the file
  // Optional: a calibration file whose lens (resolution, intrinsics, distortion) is held, so
  // that only the pose is solved (4 points suffice).
  std::string calibrate_lens;
};

// Runs until the window closes or the script quits; returns the exit code (0, or 1 after a
// script error, which is printed to `log`). InputError / gl::GlError for what stops it
// before the window is usable.
int run_window_app(const WindowOptions& options, std::ostream& log);

}  // namespace ca
