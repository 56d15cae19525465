// What a headless screenshot asks for (ca-view --headless --screenshot): the file, the image
// size, the view, the display settings and the material and light choice; and the parsers of
// the flags that describe a view. Below viewer/screenshot.h and viewer/script.h, which both
// use it.
#pragma once

#include <string>

#include "common/base/types.h"
#include "common/evaluation/eval_request.h"
#include "viewer/camera.h"
#include "viewer/renderer.h"

namespace ca {

struct ScreenshotRequest {
  std::string file;
  std::string png;
  std::string hdr;  // optional: the view's linear radiance (cd/m² per channel), .hdr or .exr
  int width = 1280, height = 800;
  bool grid_plane = false;      // draw the grids' false-colour planes (viewer/grid_overlay.h)
  double grid_target_lx = 300;  // the grids' target illuminance (their numbers, the card)
  ViewRequest view;
  RenderSettings render;
  EvalRequest eval;
};

}  // namespace ca
