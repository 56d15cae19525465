cmake_minimum_required(VERSION 3.25)
project(ColoredArchitecture VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CA_WERROR "Treat warnings as errors (on in CI)" OFF)
option(CA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(CA_BUILD_BENCH "Build the benchmarks" ON)

# Sanitizers for the whole build: CA_SANITIZE=address,undefined or CA_SANITIZE=thread (a
# separate build folder; see .ci/run). Every finding aborts the program (no recovery).
set(CA_SANITIZE "" CACHE STRING "Sanitizers: address,undefined | thread | empty for none")
if(CA_SANITIZE)
  string(REPLACE "," ";" ca_sanitizers "${CA_SANITIZE}")
  foreach(s IN LISTS ca_sanitizers)
    if(NOT s MATCHES "^(address|undefined|thread|leak)$")
      message(FATAL_ERROR "CA_SANITIZE: unknown sanitizer '${s}' (address, undefined, thread, leak)")
    endif()
  endforeach()
  if("thread" IN_LIST ca_sanitizers AND "address" IN_LIST ca_sanitizers)
    message(FATAL_ERROR "CA_SANITIZE: thread and address cannot be combined")
  endif()
  add_compile_options(-fsanitize=${CA_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${CA_SANITIZE})
endif()

# Fuzzing (fuzz/): CA_FUZZ=ON with clang instruments everything for libFuzzer, with ASan and
# UBSan, and builds the fuzz-* executables.
option(CA_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(CA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CA_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings live in one INTERFACE target so every project target gets the same set.
add_library(ca_warnings INTERFACE)
target_compile_options(ca_warnings INTERFACE -Wall -Wextra -Wshadow -Wconversion -Wno-sign-conversion)
if(CA_WERROR)
  target_compile_options(ca_warnings INTERFACE -Werror)
endif()

# --- dependencies (Debian 12 packages; see setup.sh) ---
find_package(Threads REQUIRED)
find_package(MPI REQUIRED COMPONENTS C)
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "parallel HDF5 is required (Debian: libhdf5-openmpi-dev)")
endif()
find_package(embree 3.13 REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TinyGLTF REQUIRED)  # glTF 2.0 in (common/scene/gltf_reader.h) and out (viewer/gltf_export.h)
find_package(CLI11 REQUIRED)
find_package(OpenEXR 3 CONFIG REQUIRED)  # ca-pathtrace's .exr images
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glfw3 3.3 REQUIRED)
# Projector calibration from correspondences (viewer/calibration_solver.h).
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(LCMS2 REQUIRED IMPORTED_TARGET lcms2)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

# HDF5's variables into one imported target, so users just link ca::hdf5.
add_library(ca_hdf5 INTERFACE)
target_include_directories(ca_hdf5 SYSTEM INTERFACE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(ca_hdf5 INTERFACE ${HDF5_C_LIBRARIES} MPI::MPI_C)
target_compile_definitions(ca_hdf5 INTERFACE ${HDF5_DEFINITIONS} ${HDF5_C_DEFINITIONS}
  OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)

add_subdirectory(common)
add_subdirectory(precompute)
add_subdirectory(viewer)

if(CA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
  add_subdirectory(fuzz)
endif()
if(CA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
