# One GoogleTest binary per library, registered with CTest.
add_executable(common_tests
  common/error_test.cpp
  common/scene_test.cpp
  common/json_reader_test.cpp
  common/triangulate_test.cpp
  common/h5_test.cpp
  common/model_file_test.cpp
  common/sun_test.cpp
  common/colour_test.cpp
  common/icc_test.cpp
  common/equations_test.cpp
  common/cie_sky_test.cpp
  common/sky_dome_test.cpp
  common/patches_test.cpp
  common/example_scenes_test.cpp
)
target_link_libraries(common_tests PRIVATE ca_common ca_warnings GTest::gtest_main)
target_compile_definitions(common_tests PRIVATE
  CA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CA_BINARY_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(common_tests WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60)

add_executable(precompute_tests
  precompute/progress_test.cpp
  precompute/symbolic_exchange_test.cpp
  precompute/ray_scene_test.cpp
  precompute/form_factors_test.cpp
)
target_link_libraries(precompute_tests PRIVATE ca_precompute ca_warnings GTest::gtest_main)
target_compile_definitions(precompute_tests PRIVATE
  CA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CA_BINARY_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(precompute_tests WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60)

# Parallel HDF5: its own main (MPI_Init), run on 2 ranks by mpirun (root allowed in containers).
add_executable(h5_parallel_mpi_test precompute/h5_parallel_test.cpp)
target_link_libraries(h5_parallel_mpi_test PRIVATE ca_precompute ca_warnings GTest::gtest)
add_test(NAME h5_parallel_mpi
  COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
          $<TARGET_FILE:h5_parallel_mpi_test>)
set_tests_properties(h5_parallel_mpi PROPERTIES PROCESSORS 2 TIMEOUT 120
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")

add_test(NAME ca_sun.SpaPaperExample
  COMMAND ca-sun --lat 39.742476 --lon -105.1786 --tz -7 --date 2003-10-17 --time 12:30:30
          --elevation 1830.14 --pressure 820 --temperature 11 --delta-t 67)
set_tests_properties(ca_sun.SpaPaperExample PROPERTIES PASS_REGULAR_EXPRESSION "zenith +50\\.11162")

add_test(NAME ca_sky.ClearSkyZenithIsOne COMMAND ca-sky --type 12 --sun 30,180 --at 90,0 --at 0,180)
set_tests_properties(ca_sky.ClearSkyZenithIsOne PROPERTIES PASS_REGULAR_EXPRESSION
  "type 12, CIE standard clear sky.*diffuse horizontal illuminance: 10000 lx.*azimuth 0 deg: relative 1\\.000000000")
add_test(NAME ca_sky.RejectsTypeZero COMMAND ca-sky --type 0 --sun 30,180)
set_tests_properties(ca_sky.RejectsTypeZero PROPERTIES PASS_REGULAR_EXPRESSION
  "ca-sky: CIE sky type 0 is not one of 1\\.\\.15")
