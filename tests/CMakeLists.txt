# One GoogleTest binary per library, registered with CTest.
add_executable(common_tests
  common/error_test.cpp
)
target_link_libraries(common_tests PRIVATE ca_common ca_warnings GTest::gtest_main)
target_compile_definitions(common_tests PRIVATE
  CA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CA_BINARY_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(common_tests WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60)

add_executable(precompute_tests
  precompute/progress_test.cpp
)
target_link_libraries(precompute_tests PRIVATE ca_precompute ca_warnings GTest::gtest_main)
target_compile_definitions(precompute_tests PRIVATE
  CA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CA_BINARY_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(precompute_tests WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60)
