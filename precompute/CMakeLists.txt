# ca_precompute: visibility, form factors, symbolic light exchange, parallel HDF5 output.
add_library(ca_precompute STATIC
  progress.cpp
  h5_parallel.cpp
  ray_scene.cpp
  form_factors.cpp
  direct_light.cpp
  openings.cpp
  portal_culling.cpp
  half_space_clearance.cpp
  symbolic_exchange.cpp
  checkpoint.cpp
  stop_signal.cpp
  precompute.cpp
  distribution.cpp
  mpi_exchange.cpp
  model_writer.cpp
  reference.cpp
  precompute_request.cpp
)
target_include_directories(ca_precompute PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ca_precompute
  PUBLIC ca_common embree MPI::MPI_C Threads::Threads
  PRIVATE ca_warnings nlohmann_json::nlohmann_json CLI11::CLI11)

function(ca_precompute_tool name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ca_precompute ca_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)
endfunction()

ca_precompute_tool(ca-precompute cmd/ca-precompute.cpp)
ca_precompute_tool(ca-reference cmd/ca-reference.cpp)

# ca_pathtrace: the independent Monte Carlo reference (docs/pathtrace.md). Its own Embree BVH
# over the scene's triangles; shares only the scene reader and the sky, sun and colour maths
# (ca_common) with the radiosity path, and the progress line of ca_precompute.
add_library(ca_pathtrace STATIC
  pathtrace/tracer_scene.cpp
  pathtrace/sampler.cpp
  pathtrace/environment.cpp
  pathtrace/integrator.cpp
  pathtrace/point_estimates.cpp
  pathtrace/camera.cpp
  pathtrace/tables.cpp
  pathtrace/render.cpp
  pathtrace/request.cpp
)
target_include_directories(ca_pathtrace PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ca_pathtrace
  PUBLIC ca_precompute
  PRIVATE ca_warnings CLI11::CLI11)
add_executable(ca-pathtrace cmd/ca-pathtrace.cpp)
target_link_libraries(ca-pathtrace PRIVATE ca_pathtrace ca_warnings CLI11::CLI11)
