# ca_common: scene, patches, sky and sun, colour, the file schema and the CPU evaluator.
# No MPI, Embree or GL calls here. HDF5 is the parallel build (the only one installed next
# to it), used through its serial interface only.
add_library(ca_common STATIC
  error.cpp
  json_locator.cpp
  messages.cpp
  text_file.cpp
  json_reader.cpp
  obj_reader.cpp
  triangulate.cpp
  scene.cpp
  h5.cpp
  model_file.cpp
  sun.cpp
  colour.cpp
  icc.cpp
  equations.cpp
  evaluator.cpp
  eval_request.cpp
  csv_output.cpp
  atomic_write.cpp
  flag_values.cpp
  hdr_image.cpp
  variant.cpp
  parallel.cpp
  compare.cpp
  cie_sky.cpp
  sky_dome.cpp
  region_mesher.cpp
  patches.cpp
  example_scenes.cpp
  tool_main.cpp
)
target_include_directories(ca_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ca_common
  PUBLIC glm::glm ca_hdf5
  PRIVATE ca_warnings CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::LCMS2)
# HDR images (common/hdr_image.h): OpenEXR for .exr.
find_package(OpenEXR REQUIRED CONFIG)
target_link_libraries(ca_common PRIVATE OpenEXR::OpenEXR)

# Thin command-line tools over ca_common; each only parses its arguments.
function(ca_common_tool name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ca_common ca_warnings CLI11::CLI11)
endfunction()
ca_common_tool(ca-sun cmd/ca-sun.cpp)
ca_common_tool(ca-sky cmd/ca-sky.cpp)
ca_common_tool(ca-examples cmd/ca-examples.cpp)
target_compile_definitions(ca-examples PRIVATE CA_CORNELL_SOURCE="${PROJECT_SOURCE_DIR}/examples/cornell-box")
ca_common_tool(ca-eval cmd/ca-eval.cpp)
