// ca-view --headless --screenshot: one view of one material and light choice as PNG, and
// optionally the same view's linear radiance as an HDR image (--hdr).
#pragma once

#include <iosfwd>

#include "viewer/screenshot_request.h"

namespace ca {

// Writes the screenshot (and the HDR image when request.hdr is set); progress and what was
// drawn go to `log` (may be null). InputError for a missing or bad file, bad flags or an
// output that cannot be written (nothing partial is left); gl::GlError if the context fails.
void render_screenshot(const ScreenshotRequest& request, std::ostream* log);

}  // namespace ca
