# ca_viewer: streaming the file into GPU buffers, evaluation in compute shaders, drawing and
# headless screenshots (OpenGL 4.5 core through EGL; the same renderer serves a GLFW window).
add_library(ca_viewer STATIC
  gl.cpp
  egl_context.cpp
  gpu_model.cpp
  gpu_shaders.cpp
  gpu_evaluator.cpp
  camera.cpp
  tone_map.cpp
  renderer.cpp
  stb_image_write.cpp
  screenshot.cpp
  headless.cpp
  smooth_corners.cpp
  projector_compensation.cpp
  projector_calibration.cpp
  surface_reflectance.cpp
  projector.cpp
  projector_gpu.cpp
  calibration_points.cpp
  calibration_solver.cpp
  calibration_request.cpp
  calibration_session.cpp
  projector_radiometry.cpp
  projector_radiometry_request.cpp
  colour_card.cpp
  rooms.cpp
  session.cpp
  script.cpp
  window_app.cpp
  display_source.cpp
  display_model.cpp
  cpu_display.cpp
  gltf_export.cpp
  grid_overlay.cpp
)
target_include_directories(ca_viewer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ca_viewer
  PUBLIC ca_common OpenGL::OpenGL OpenGL::EGL
  PRIVATE ca_warnings PkgConfig::STB PkgConfig::IMGUI glfw)
# Colour cards: PDF and PNG pages through cairo; CLI11 for their flags.
target_link_libraries(ca_viewer PRIVATE PkgConfig::CAIRO CLI11::CLI11)
# glTF out (viewer/gltf_export.h).
target_link_libraries(ca_viewer PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
# Projector calibration: solvePnP, calibrateCamera, projectPoints.
target_link_libraries(ca_viewer PRIVATE opencv_core opencv_calib3d)

add_executable(ca-view cmd/ca-view.cpp)
target_link_libraries(ca-view PRIVATE ca_viewer ca_warnings CLI11::CLI11)

add_executable(ca-calibrate-projector cmd/ca-calibrate-projector.cpp)
target_link_libraries(ca-calibrate-projector PRIVATE ca_viewer ca_warnings CLI11::CLI11)
