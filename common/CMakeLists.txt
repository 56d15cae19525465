# ca_common: scene, patches, sky and sun, colour, the file schema and the CPU evaluator.
# No MPI, Embree or GL calls here. HDF5 is the parallel build (the only one installed next
# to it), used through its serial interface only.
add_library(ca_common STATIC
  error.cpp
)
target_include_directories(ca_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ca_common
  PUBLIC glm::glm ca_hdf5
  PRIVATE ca_warnings nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader PkgConfig::LCMS2)

# Thin command-line tools over ca_common; each only parses its arguments.
function(ca_common_tool name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ca_common ca_warnings CLI11::CLI11)
endfunction()
