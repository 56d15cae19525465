# Benchmarks print tables; they are not timed tests.

add_executable(bench-form-factors form_factor_convergence.cpp)
target_link_libraries(bench-form-factors PRIVATE ca_precompute ca_warnings CLI11::CLI11)

add_executable(bench-eval-error eval_vs_reference.cpp)
target_link_libraries(bench-eval-error PRIVATE ca_precompute ca_warnings CLI11::CLI11)

add_executable(bench-viewer-latency viewer_edit_latency.cpp)
target_link_libraries(bench-viewer-latency PRIVATE ca_viewer ca_precompute ca_warnings CLI11::CLI11)
