# Benchmarks print tables; they are not timed tests.

add_executable(bench-form-factors form_factor_convergence.cpp)
target_link_libraries(bench-form-factors PRIVATE ca_precompute ca_warnings CLI11::CLI11)

add_executable(bench-eval-error eval_vs_reference.cpp)
target_link_libraries(bench-eval-error PRIVATE ca_precompute ca_warnings CLI11::CLI11)

add_executable(bench-viewer-latency viewer_edit_latency.cpp)
target_link_libraries(bench-viewer-latency PRIVATE ca_viewer ca_precompute ca_warnings CLI11::CLI11)

# Edits with the incremental solve (docs/method.md, "The incremental solve").
add_executable(bench-edit-latency edit_latency.cpp)
target_link_libraries(bench-edit-latency PRIVATE ca_precompute ca_warnings CLI11::CLI11
  nlohmann_json::nlohmann_json)

# The speed/accuracy trade (docs/tradeoff.md): each precompute runs as a child ca-precompute.
add_executable(bench-tradeoff tradeoff.cpp tradeoff_plan.cpp child_process.cpp tradeoff_measure.cpp
  tradeoff_gpu.cpp tradeoff_report.cpp tradeoff_plot.cpp tradeoff_sweep.cpp)
target_link_libraries(bench-tradeoff PRIVATE ca_viewer ca_precompute ca_warnings CLI11::CLI11
  nlohmann_json::nlohmann_json PkgConfig::CAIRO)
target_compile_definitions(bench-tradeoff PRIVATE CA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CA_PRECOMPUTE_EXE="$<TARGET_FILE:ca-precompute>")
add_dependencies(bench-tradeoff ca-precompute)
if(CA_BUILD_TESTS)
  # Smoke test, not timing: --quick writes the page (with a table for every scene) and two PNGs.
  set(ca_tradeoff_dir ${PROJECT_BINARY_DIR}/test-output/tradeoff-quick)
  add_test(NAME bench.TradeoffQuickRuns
    COMMAND sh -c "rm -rf ${ca_tradeoff_dir} && $<TARGET_FILE:bench-tradeoff> --quick --out ${ca_tradeoff_dir} --work ${ca_tradeoff_dir}/work && for s in cornell-box window-room storey; do grep -q \"^## $s \" ${ca_tradeoff_dir}/tradeoff.md || exit 1; done && grep -q '^| \\*\\*draft\\*\\* |' ${ca_tradeoff_dir}/tradeoff.md && for p in time size; do test \"$(head -c 4 ${ca_tradeoff_dir}/tradeoff-error-vs-$p.png | od -An -tx1 | tr -d ' ')\" = 89504e47 || exit 1; done && echo tradeoff-outputs-ok")
  set_tests_properties(bench.TradeoffQuickRuns PROPERTIES TIMEOUT 180 PASS_REGULAR_EXPRESSION "tradeoff-outputs-ok"
    ENVIRONMENT "EGL_PLATFORM=surfaceless")
endif()

# The physical error of the presets against ca-pathtrace (docs/pathtrace.md, docs/truth.md).
add_executable(bench-truth truth.cpp truth_compare.cpp)
target_link_libraries(bench-truth PRIVATE ca_pathtrace ca_precompute ca_warnings CLI11::CLI11)
target_compile_definitions(bench-truth PRIVATE CA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(CA_BUILD_TESTS)
  # Smoke test, not the measurement: one scene, the draft preset, a loose truth.
  add_test(NAME bench.TruthQuickRuns
    COMMAND $<TARGET_FILE:bench-truth> --scenes cornell-box --presets draft --skies 12 --grid 2x2
            --probes 20 --per-material 2 --sensor-error 0.1 --probe-error 0.1 --threads 2
            --probe-detail ${CMAKE_CURRENT_BINARY_DIR}/truth-quick-probes.csv)
  set_tests_properties(bench.TruthQuickRuns PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION
    "\\| cornell-box \\| CIE 12 \\+ sun \\| draft \\| [0-9]+ .*\\| cornell-box \\| lamps only \\| draft \\|.*per material, mean / median: floor [-+][0-9.]+ / [-+][0-9.]+ %.*probe detail: [1-9][0-9]* probes written")
endif()

# The viewer's HDR picture against ca-pathtrace (docs/viewer.md, "The picture against the path
# tracer").
add_executable(bench-viewer-truth viewer_truth.cpp viewer_truth_compare.cpp)
target_link_libraries(bench-viewer-truth PRIVATE ca_viewer ca_pathtrace ca_precompute ca_warnings
  CLI11::CLI11)
if(CA_BUILD_TESTS)
  # Smoke test, not the measurement: the tests' draft model, a tiny image, few samples.
  add_test(NAME bench.ViewerTruthQuickRuns
    COMMAND $<TARGET_FILE:bench-viewer-truth> ${PROJECT_SOURCE_DIR}/examples/window-room/scene.json
            ${PROJECT_BINARY_DIR}/viewer-test-window-room.h5 --times 13:00 --size 80x50
            --pixel-samples 8 --threads 2)
  set_tests_properties(bench.ViewerTruthQuickRuns PROPERTIES TIMEOUT 120
    FIXTURES_REQUIRED viewer_model ENVIRONMENT "EGL_PLATFORM=surfaceless" PASS_REGULAR_EXPRESSION
    "\\| 13:00 \\| [0-9.]+°, [0-9.]+° \\| [1-9][0-9]* \\| [0-9.]+ % \\| [0-9.]+ % \\| [1-9][0-9]* \\|")
endif()
