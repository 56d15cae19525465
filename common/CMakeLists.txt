# ca_common: scene, patches, sky and sun, colour, the file schema and the CPU evaluator, one
# sub-folder per concept.
# No MPI, Embree or GL calls here. HDF5 is the parallel build (the only one installed next
# to it), used through its serial interface only.
add_library(ca_common STATIC
  # base/: errors, messages, threads, the tools' one way out
  base/error.cpp
  base/flag_values.cpp
  base/messages.cpp
  base/parallel.cpp
  base/tool_main.cpp
  # scene/: scene.json, OBJ/MTL, triangles and patches, the examples
  scene/example_scenes.cpp
  scene/gltf_reader.cpp
  scene/grids.cpp
  scene/ifc/ifc_import.cpp
  scene/ifc/ifc_reader.cpp
  scene/ifc/step_file.cpp
  scene/obj_reader.cpp
  scene/patches.cpp
  scene/region_mesher.cpp
  scene/room_outline.cpp
  scene/scene.cpp
  scene/triangulate.cpp
  # light/: sky, sky dome and sun
  light/cie_sky.cpp
  light/photometry.cpp
  light/sky_dome.cpp
  light/sun.cpp
  # colour/: colour maths and ICC
  colour/colour.cpp
  colour/icc.cpp
  # file/: HDF5, the model file, CSV/JSON/HDR and safe writes
  file/atomic_write.cpp
  file/csv_output.cpp
  file/h5.cpp
  file/hdr_image.cpp
  file/json_locator.cpp
  file/json_reader.cpp
  file/model_file_layout.cpp
  file/model_file_writer.cpp
  file/model_file.cpp
  file/text_file.cpp
  # evaluation/: the equations, the CPU evaluator and what edits them
  evaluation/compare.cpp
  evaluation/equations.cpp
  evaluation/eval_request.cpp
  evaluation/evaluator.cpp
  evaluation/grid_stats.cpp
  evaluation/incremental_solve.cpp
  evaluation/variant.cpp
)
target_include_directories(ca_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ca_common
  PUBLIC glm::glm ca_hdf5
  PRIVATE ca_warnings CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::LCMS2)
# HDR images (common/file/hdr_image.h): OpenEXR for .exr.
find_package(OpenEXR REQUIRED CONFIG)
target_link_libraries(ca_common PRIVATE OpenEXR::OpenEXR)
# glTF models as geometry (common/scene/gltf_reader.h).
target_link_libraries(ca_common PRIVATE TinyGLTF::TinyGLTF)

# IFC in (common/scene/ifc/): IFC++ and its CSG kernel Carve (Debian's libifcplusplus-dev, whose
# headers need Boost's). Its libraries live outside the linker's path; its headers are system
# headers, so our warnings stay on our code.
find_library(CA_IFCPP_LIBRARY IfcPlusPlus PATHS /usr/lib/ifcplusplus REQUIRED NO_DEFAULT_PATH)
find_library(CA_CARVE_LIBRARY carve PATHS /usr/lib/ifcplusplus REQUIRED NO_DEFAULT_PATH)
find_path(CA_IFCPP_INCLUDE ifcpp/model/BuildingModel.h REQUIRED)
find_path(CA_BOOST_INCLUDE boost/unordered_map.hpp REQUIRED)
target_include_directories(ca_common SYSTEM PRIVATE ${CA_IFCPP_INCLUDE} ${CA_BOOST_INCLUDE})
target_link_libraries(ca_common PUBLIC ${CA_IFCPP_LIBRARY} ${CA_CARVE_LIBRARY})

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
ca_common_tool(ca-import-ifc cmd/ca-import-ifc.cpp)
