# Fuzz targets (docs: fuzz/README.md). Every build makes replay-NAME (the target + replay_main)
# and CTest replays the committed corpus and crashes through it; with CA_FUZZ=ON (clang) the
# build also makes fuzz-NAME, the libFuzzer executable that fuzz/run.sh runs. Further
# arguments are sources compiled into the target (the GL-free parts of viewer/ it reads with).
function(ca_fuzz_target name)
  add_executable(replay-${name} replay_main.cpp ${name}_fuzz.cpp ${ARGN})
  target_link_libraries(replay-${name} PRIVATE ca_common ca_warnings)
  add_test(NAME fuzz_replay.${name}
    COMMAND replay-${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
            ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${name})
  set_tests_properties(fuzz_replay.${name} PROPERTIES TIMEOUT 300)
  if(CA_FUZZ)
    add_executable(fuzz-${name} ${name}_fuzz.cpp ${ARGN})
    target_link_libraries(fuzz-${name} PRIVATE ca_common ca_warnings)
    target_link_options(fuzz-${name} PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()

ca_fuzz_target(obj)
ca_fuzz_target(scene)
ca_fuzz_target(variant)
ca_fuzz_target(model_file)
ca_fuzz_target(projector_calibration
  ${PROJECT_SOURCE_DIR}/viewer/projector_calibration.cpp
  ${PROJECT_SOURCE_DIR}/viewer/projector_compensation.cpp
  ${PROJECT_SOURCE_DIR}/viewer/camera.cpp)
ca_fuzz_target(calibration_points
  ${PROJECT_SOURCE_DIR}/viewer/calibration_points.cpp
  ${PROJECT_SOURCE_DIR}/viewer/projector_calibration.cpp
  ${PROJECT_SOURCE_DIR}/viewer/projector_compensation.cpp
  ${PROJECT_SOURCE_DIR}/viewer/camera.cpp)
# The script runs on a headless ViewerSession: the viewer library, and the model it opens
# (fuzz/corpus/model_file/furnace-draft.h5).
ca_fuzz_target(viewer_script)
set(viewer_script_targets replay-viewer_script)
if(CA_FUZZ)
  list(APPEND viewer_script_targets fuzz-viewer_script)
endif()
foreach(t IN LISTS viewer_script_targets)
  target_link_libraries(${t} PRIVATE ca_viewer)
  target_compile_definitions(${t} PRIVATE CA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
