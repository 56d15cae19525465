# One GoogleTest binary per library, registered with CTest.
add_executable(common_tests
  common/error_test.cpp
  common/scene_test.cpp
  common/grids_test.cpp
  common/gltf_reader_test.cpp
  common/ifc_import_test.cpp
  common/photometry_test.cpp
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
  common/variant_test.cpp
  common/hdr_image_test.cpp
  common/tool_main_test.cpp
  common/csv_output_test.cpp
  common/atomic_write_test.cpp
)
target_link_libraries(common_tests PRIVATE ca_common ca_warnings GTest::gtest_main CLI11::CLI11)
target_compile_definitions(common_tests PRIVATE
  CA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CA_BINARY_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(common_tests WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60)

add_executable(precompute_tests
  precompute/progress_test.cpp
  precompute/symbolic_exchange_test.cpp
  precompute/radiosity_test.cpp
  precompute/ray_scene_test.cpp
  precompute/form_factors_test.cpp
  precompute/distribution_test.cpp
  precompute/extremes_test.cpp
  precompute/model_scope_test.cpp
  precompute/light_scale_test.cpp
  precompute/tail_closure_test.cpp
  precompute/incremental_solve_test.cpp
  precompute/pathtrace_test.cpp
  precompute/portal_culling_test.cpp
  precompute/half_space_clearance_test.cpp
  precompute/checkpoint_unit_test.cpp
)
target_link_libraries(precompute_tests PRIVATE ca_precompute ca_pathtrace ca_warnings GTest::gtest_main)
target_compile_definitions(precompute_tests PRIVATE
  CA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CA_BINARY_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(precompute_tests WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60)

# Validation against references that share nothing with the solver (CIE 171:2006 cases, the
# split-flux daylight factor): docs/validation.md.
add_executable(validation_tests
  validation/cie171_test.cpp
  validation/ground_light_test.cpp
)
target_link_libraries(validation_tests PRIVATE ca_precompute ca_warnings GTest::gtest_main)
target_compile_definitions(validation_tests PRIVATE
  CA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CA_BINARY_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(validation_tests WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60)

# Parallel HDF5: its own main (MPI_Init), run on 2 ranks by mpirun (root allowed in containers).
add_executable(h5_parallel_mpi_test precompute/h5_parallel_test.cpp)
target_link_libraries(h5_parallel_mpi_test PRIVATE ca_precompute ca_warnings GTest::gtest)
add_test(NAME h5_parallel_mpi
  COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
          $<TARGET_FILE:h5_parallel_mpi_test>)
set_tests_properties(h5_parallel_mpi PROPERTIES PROCESSORS 2 TIMEOUT 120
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")

# Distributed precompute (docs/distributed.md): 2 ranks and 1 rank give the same datasets; a bad scene
# on 2 ranks fails once, cleanly; the cluster scripts parse and dry-run.
find_program(CA_H5DIFF h5diff REQUIRED)
set(ca_mpi_env "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
add_test(NAME ca_precompute_mpi.TwoRanksMatchOne
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/precompute/mpi_precompute_test.sh identical
          ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:ca-precompute> ${CA_H5DIFF}
          ${PROJECT_SOURCE_DIR}/examples/window-room/scene.json
          ${PROJECT_BINARY_DIR}/test-output/mpi-identical)
set_tests_properties(ca_precompute_mpi.TwoRanksMatchOne PROPERTIES PROCESSORS 2 TIMEOUT 180
  ENVIRONMENT "${ca_mpi_env}")
# The same with symbolic bounces, so that patch sums travel between 3 ranks (fetch).
add_test(NAME ca_precompute_mpi.ThreeRanksMatchOneWithSymbolicBounces
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/precompute/mpi_precompute_test.sh identical
          ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:ca-precompute> ${CA_H5DIFF}
          ${PROJECT_SOURCE_DIR}/examples/window-room/scene.json
          ${PROJECT_BINARY_DIR}/test-output/mpi-symbolic 3
          --patch-size 0.5 --bounces 3 --exact-bounces 1)
set_tests_properties(ca_precompute_mpi.ThreeRanksMatchOneWithSymbolicBounces PROPERTIES
  PROCESSORS 2 TIMEOUT 180 ENVIRONMENT "${ca_mpi_env}")
add_test(NAME ca_precompute_mpi.BadSceneFailsOnceWithoutFile
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/precompute/mpi_precompute_test.sh bad-scene
          ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:ca-precompute>
          ${PROJECT_BINARY_DIR}/test-output/mpi-bad-scene)
set_tests_properties(ca_precompute_mpi.BadSceneFailsOnceWithoutFile PROPERTIES PROCESSORS 2
  TIMEOUT 60 ENVIRONMENT "${ca_mpi_env}")
# Checkpoints (docs/distributed.md, "Checkpoints"): a run killed mid-stage (SIGTERM, SIGKILL, a
# rank of two) resumes to the same datasets; a checkpoint of other settings is refused.
add_test(NAME ca_precompute_checkpoint.KilledRunsResumeToTheSameFile
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/precompute/checkpoint_test.sh single
          ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:ca-precompute> ${CA_H5DIFF}
          ${PROJECT_SOURCE_DIR}/examples/window-room/scene.json
          ${PROJECT_BINARY_DIR}/test-output/checkpoint-single)
set_tests_properties(ca_precompute_checkpoint.KilledRunsResumeToTheSameFile PROPERTIES TIMEOUT 240)
add_test(NAME ca_precompute_checkpoint.KilledInTheBouncesResumesToTheSameFile
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/precompute/checkpoint_test.sh bounces
          ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:ca-precompute> ${CA_H5DIFF}
          ${PROJECT_SOURCE_DIR}/examples/window-room/scene.json
          ${PROJECT_BINARY_DIR}/test-output/checkpoint-bounces)
set_tests_properties(ca_precompute_checkpoint.KilledInTheBouncesResumesToTheSameFile PROPERTIES
  TIMEOUT 240)
add_test(NAME ca_precompute_checkpoint.KilledRankResumesToTheSameFile
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/precompute/checkpoint_test.sh rank
          ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:ca-precompute> ${CA_H5DIFF}
          ${PROJECT_SOURCE_DIR}/examples/window-room/scene.json
          ${PROJECT_BINARY_DIR}/test-output/checkpoint-rank)
set_tests_properties(ca_precompute_checkpoint.KilledRankResumesToTheSameFile PROPERTIES
  PROCESSORS 2 TIMEOUT 240 ENVIRONMENT "${ca_mpi_env}")
add_test(NAME cluster.ScriptsParseAndDryRun
  COMMAND bash -c "bash -n ${PROJECT_SOURCE_DIR}/cluster/ca-precompute.slurm && bash ${PROJECT_SOURCE_DIR}/cluster/run-mpirun.sh -d -s scene.json -o out/x.h5 -p draft -n 3 -b ca-precompute -- --bounces 2")
set_tests_properties(cluster.ScriptsParseAndDryRun PROPERTIES PASS_REGULAR_EXPRESSION
  "^mpirun -n 3 .*ca-precompute scene\\.json --preset draft -o out/x\\.h5 --report out/x\\.h5\\.report\\.json --checkpoint out/x\\.h5\\.checkpoint --bounces 2 > out/x\\.h5\\.log")
# The batch script under a live private Slurm (munged, slurmctld, slurmd started by the test):
# 2 tasks equal one process, a bad scene fails the job. Skipped (77) where Slurm can't start.
add_test(NAME cluster.SlurmLiveJob
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cluster/slurm_live_test.sh
          $<TARGET_FILE:ca-precompute> ${CA_H5DIFF}
          ${PROJECT_SOURCE_DIR}/examples/window-room/scene.json
          ${PROJECT_BINARY_DIR}/test-output/slurm-live)
set_tests_properties(cluster.SlurmLiveJob PROPERTIES PROCESSORS 2 TIMEOUT 300
  SKIP_RETURN_CODE 77 ENVIRONMENT "${ca_mpi_env}")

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

# Viewer: GPU evaluation and headless drawing through EGL (Mesa llvmpipe without a GPU).
# The small model they share is precomputed once by a fixture (or on first use).
add_executable(viewer_tests
  viewer/viewer_test_support.cpp
  viewer/gpu_evaluator_test.cpp
  viewer/screenshot_test.cpp
  viewer/rooms_test.cpp
  viewer/window_session_test.cpp
  viewer/session_test.cpp
  viewer/projector_loop_test.cpp
  viewer/projector_test.cpp
  viewer/projector_gpu_test.cpp
  viewer/calibration_test.cpp
  viewer/calibration_session_test.cpp
  viewer/projector_radiometry_test.cpp
  viewer/colour_card_test.cpp
  viewer/display_model_test.cpp
  viewer/perceived_view_test.cpp
  viewer/window_view_test.cpp
  viewer/gltf_grid_test.cpp
  viewer/script_test.cpp
  viewer/projector_radiometry_cli_test.cpp  # last: its headless runs end the EGL contexts
)
target_link_libraries(viewer_tests PRIVATE ca_viewer ca_precompute ca_warnings GTest::gtest_main)
target_link_libraries(viewer_tests PRIVATE PkgConfig::STB CLI11::CLI11)  # colour-card PNG checks, flags
target_compile_definitions(viewer_tests PRIVATE
  CA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CA_BINARY_DIR="${PROJECT_BINARY_DIR}"
  CA_VIEW_BINARY="$<TARGET_FILE:ca-view>")
add_dependencies(viewer_tests ca-view ca-eval)
target_link_libraries(viewer_tests PRIVATE TinyGLTF::TinyGLTF)  # reads the exported glTF
add_test(NAME viewer_tests.precompute_window_room
  COMMAND ca-precompute ${PROJECT_SOURCE_DIR}/examples/window-room/scene.json
          -o ${PROJECT_BINARY_DIR}/viewer-test-window-room.h5 --preset draft --sky-level 3 --rays 64)
set_tests_properties(viewer_tests.precompute_window_room PROPERTIES FIXTURES_SETUP viewer_model)
gtest_discover_tests(viewer_tests WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60
  PROPERTIES FIXTURES_REQUIRED viewer_model ENVIRONMENT "EGL_PLATFORM=surfaceless")

# ca-precompute on the command line: the dry-run report, and bad input ends with a message.
# ca-view's headless outputs besides screenshots: a projector image and a colour card.
add_test(NAME ca_view.HeadlessProjectorImage
  COMMAND sh -c "mkdir -p ${PROJECT_BINARY_DIR}/test-output && $<TARGET_FILE:ca-view> ${PROJECT_BINARY_DIR}/viewer-test-window-room.h5 --headless --material jamb=#ff8800 --projector ${PROJECT_SOURCE_DIR}/examples/window-room/projector.json --projector-out ${PROJECT_BINARY_DIR}/test-output/projector.png --projector-mask ${PROJECT_BINARY_DIR}/test-output/projector-mask.png --ambient 20 && test -s ${PROJECT_BINARY_DIR}/test-output/projector.png && test -s ${PROJECT_BINARY_DIR}/test-output/projector-mask.png && echo written")
set_tests_properties(ca_view.HeadlessProjectorImage PROPERTIES FIXTURES_REQUIRED viewer_model
  ENVIRONMENT "EGL_PLATFORM=surfaceless" PASS_REGULAR_EXPRESSION "written")
add_test(NAME ca_view.HeadlessColourCard
  COMMAND sh -c "mkdir -p ${PROJECT_BINARY_DIR}/test-output && $<TARGET_FILE:ca-view> ${PROJECT_BINARY_DIR}/viewer-test-window-room.h5 --headless --card-pdf ${PROJECT_BINARY_DIR}/test-output/card.pdf --size 320x200 && head -c 5 ${PROJECT_BINARY_DIR}/test-output/card.pdf")
set_tests_properties(ca_view.HeadlessColourCard PROPERTIES FIXTURES_REQUIRED viewer_model
  ENVIRONMENT "EGL_PLATFORM=surfaceless" PASS_REGULAR_EXPRESSION "%PDF-")
# glTF out (docs/viewer.md "glTF export"): the file is written; a wrong extension fails first.
add_test(NAME ca_view.ExportGltf
  COMMAND sh -c "mkdir -p ${PROJECT_BINARY_DIR}/test-output && rm -f ${PROJECT_BINARY_DIR}/test-output/cli.glb && $<TARGET_FILE:ca-view> ${PROJECT_BINARY_DIR}/viewer-test-window-room.h5 --headless --size 80x50 --export-gltf ${PROJECT_BINARY_DIR}/test-output/cli.glb && head -c 4 ${PROJECT_BINARY_DIR}/test-output/cli.glb")
set_tests_properties(ca_view.ExportGltf PROPERTIES FIXTURES_REQUIRED viewer_model
  ENVIRONMENT "EGL_PLATFORM=surfaceless" PASS_REGULAR_EXPRESSION
  "glTF of [0-9]+ patches in 6 nodes \\(one per material\\).*glTF")
add_test(NAME ca_view.ExportGltfWithUnknownExtensionFailsCleanly
  COMMAND sh -c "rm -f ${PROJECT_BINARY_DIR}/never.obj; $<TARGET_FILE:ca-view> ${PROJECT_BINARY_DIR}/viewer-test-window-room.h5 --headless --export-gltf ${PROJECT_BINARY_DIR}/never.obj; echo exit=$?; test ! -e ${PROJECT_BINARY_DIR}/never.obj && echo no-output")
set_tests_properties(ca_view.ExportGltfWithUnknownExtensionFailsCleanly PROPERTIES
  FIXTURES_REQUIRED viewer_model PASS_REGULAR_EXPRESSION "must end in \\.glb.*exit=1.*no-output")
add_test(NAME ca_view.BadScriptLineNamesFileAndLine
  COMMAND sh -c "mkdir -p ${PROJECT_BINARY_DIR}/test-output && printf 'size 64x64\\nmaterial nosuch #ffffff\\n' > ${PROJECT_BINARY_DIR}/test-output/bad-script.txt; $<TARGET_FILE:ca-view> ${PROJECT_BINARY_DIR}/viewer-test-window-room.h5 --headless --script ${PROJECT_BINARY_DIR}/test-output/bad-script.txt; echo exit=$?")
set_tests_properties(ca_view.BadScriptLineNamesFileAndLine PROPERTIES FIXTURES_REQUIRED viewer_model
  ENVIRONMENT "EGL_PLATFORM=surfaceless" PASS_REGULAR_EXPRESSION "bad-script.txt:2: material: no material \"nosuch\".*exit=1")
# Every line is checked before any runs: a bad line 3 leaves line 2's screenshot unwritten.
add_test(NAME ca_view.BadScriptLineStopsBeforeAnyLineRuns
  COMMAND sh -c "mkdir -p ${PROJECT_BINARY_DIR}/test-output && rm -f ${PROJECT_BINARY_DIR}/test-output/never-early.png && printf 'size 64x64\\nscreenshot ${PROJECT_BINARY_DIR}/test-output/never-early.png\\nsky 99\\n' > ${PROJECT_BINARY_DIR}/test-output/bad-late-line.txt; $<TARGET_FILE:ca-view> ${PROJECT_BINARY_DIR}/viewer-test-window-room.h5 --headless --script ${PROJECT_BINARY_DIR}/test-output/bad-late-line.txt; echo exit=$?; test ! -e ${PROJECT_BINARY_DIR}/test-output/never-early.png && echo no-output")
set_tests_properties(ca_view.BadScriptLineStopsBeforeAnyLineRuns PROPERTIES FIXTURES_REQUIRED viewer_model
  ENVIRONMENT "EGL_PLATFORM=surfaceless" PASS_REGULAR_EXPRESSION "bad-late-line.txt:3: sky: a CIE sky type is 1..15.*exit=1.*no-output")
# --hdr and --display: bad input ends with a message and exit 1, and leaves no file behind.
add_test(NAME ca_view.HdrToMissingFolderFailsCleanly
  COMMAND sh -c "$<TARGET_FILE:ca-view> ${PROJECT_BINARY_DIR}/viewer-test-window-room.h5 --headless --size 64x40 --hdr ${PROJECT_BINARY_DIR}/no-such-folder/view.hdr; echo exit=$?; test ! -e ${PROJECT_BINARY_DIR}/no-such-folder && echo no-output")
set_tests_properties(ca_view.HdrToMissingFolderFailsCleanly PROPERTIES FIXTURES_REQUIRED viewer_model
  ENVIRONMENT "EGL_PLATFORM=surfaceless" PASS_REGULAR_EXPRESSION "--hdr: cannot write .*view\\.hdr.*exit=1.*no-output")
add_test(NAME ca_view.HdrWithUnknownExtensionFailsCleanly
  COMMAND sh -c "rm -f ${PROJECT_BINARY_DIR}/view.tiff; $<TARGET_FILE:ca-view> ${PROJECT_BINARY_DIR}/viewer-test-window-room.h5 --headless --size 64x40 --hdr ${PROJECT_BINARY_DIR}/view.tiff; echo exit=$?; test ! -e ${PROJECT_BINARY_DIR}/view.tiff && echo no-output")
set_tests_properties(ca_view.HdrWithUnknownExtensionFailsCleanly PROPERTIES FIXTURES_REQUIRED viewer_model
  ENVIRONMENT "EGL_PLATFORM=surfaceless" PASS_REGULAR_EXPRESSION "--hdr: .*view\\.tiff.* should end in \\.hdr.*exit=1.*no-output")
add_test(NAME ca_view.UnknownDisplayFailsCleanly
  COMMAND sh -c "rm -f ${PROJECT_BINARY_DIR}/never-display.png; $<TARGET_FILE:ca-view> ${PROJECT_BINARY_DIR}/viewer-test-window-room.h5 --headless --display filmic --screenshot ${PROJECT_BINARY_DIR}/never-display.png; echo exit=$?; test ! -e ${PROJECT_BINARY_DIR}/never-display.png && echo no-output")
set_tests_properties(ca_view.UnknownDisplayFailsCleanly PROPERTIES FIXTURES_REQUIRED viewer_model
  ENVIRONMENT "EGL_PLATFORM=surfaceless" PASS_REGULAR_EXPRESSION "--display: \"filmic\" is not one of perceived, photographic.*exit=1.*no-output")
# ca-calibrate-projector (docs/projector.md, "Calibrating on site"): the example's clicked points
# give a calibration that ca-view projects with; bad points end with file:line and exit 1.
set(ca_cal_dir ${PROJECT_BINARY_DIR}/test-output/calibrate-projector-cli)
add_test(NAME ca_calibrate_projector.ExampleSolvesAndCaViewProjectsWithIt
  COMMAND sh -c "mkdir -p ${ca_cal_dir} && $<TARGET_FILE:ca-calibrate-projector> ${PROJECT_SOURCE_DIR}/examples/window-room/projector-points.json -o ${ca_cal_dir}/cal.json && $<TARGET_FILE:ca-view> ${PROJECT_BINARY_DIR}/viewer-test-window-room.h5 --headless --projector ${ca_cal_dir}/cal.json --projector-out ${ca_cal_dir}/projector.png && test -s ${ca_cal_dir}/projector.png && echo projected")
set_tests_properties(ca_calibrate_projector.ExampleSolvesAndCaViewProjectsWithIt PROPERTIES
  FIXTURES_REQUIRED viewer_model ENVIRONMENT "EGL_PLATFORM=surfaceless" PASS_REGULAR_EXPRESSION
  "solved intrinsics and pose from 10 points.*reprojection RMS 0\\.[0-9]+ px.*click more points.*projected")
add_test(NAME ca_calibrate_projector.DuplicatePointExitsWithItsLine
  COMMAND sh -c "mkdir -p ${ca_cal_dir} && rm -f ${ca_cal_dir}/never.json && printf '{\"resolution\": [640, 400], \"output\": {\"flux_lm\": 1000},\\n\"points\": [\\n{\"world\": [1, 2, 0], \"pixel\": [10, 20]},\\n{\"world\": [1, 2, 0], \"pixel\": [30, 40]}]}\\n' > ${ca_cal_dir}/dup.json; $<TARGET_FILE:ca-calibrate-projector> ${ca_cal_dir}/dup.json -o ${ca_cal_dir}/never.json; echo exit=$?; test ! -e ${ca_cal_dir}/never.json && echo no-output")
set_tests_properties(ca_calibrate_projector.DuplicatePointExitsWithItsLine PROPERTIES PASS_REGULAR_EXPRESSION
  "dup\\.json:4: point 2 is the same model point as point 1 \\(line 3\\).*exit=1.*no-output")
add_test(NAME ca_calibrate_projector.WritesRadiometricPatterns
  COMMAND sh -c "rm -rf ${ca_cal_dir}/patterns && $<TARGET_FILE:ca-calibrate-projector> --patterns ${ca_cal_dir}/patterns --resolution 64x40 && ls ${ca_cal_dir}/patterns | wc -l")
set_tests_properties(ca_calibrate_projector.WritesRadiometricPatterns PROPERTIES PASS_REGULAR_EXPRESSION
  "wrote 37 patterns.*\n37")
add_test(NAME ca_calibrate_projector.RadiometryWithoutCardExitsWithMessage
  COMMAND sh -c "$<TARGET_FILE:ca-calibrate-projector> --radiometry m.h5 --calibration c.json --captures d --surface-out s.png; echo exit=$?")
set_tests_properties(ca_calibrate_projector.RadiometryWithoutCardExitsWithMessage PROPERTIES
  PASS_REGULAR_EXPRESSION "--radiometry needs --card X0,Y0,X1,Y1.*exit=1")
add_test(NAME ca_precompute.DryRunPrintsAndWritesReport
  COMMAND sh -c "$<TARGET_FILE:ca-precompute> ${PROJECT_SOURCE_DIR}/examples/window-room/scene.json --dry-run --report ${PROJECT_BINARY_DIR}/dry-run-report.json && grep -q '\"dropped_triangles\"' ${PROJECT_BINARY_DIR}/dry-run-report.json && grep -q '\"area_m2\"' ${PROJECT_BINARY_DIR}/dry-run-report.json")
set_tests_properties(ca_precompute.DryRunPrintsAndWritesReport PROPERTIES PASS_REGULAR_EXPRESSION
  "patches +[0-9]+.*jamb: diffuse, variable.*sensors +2")
add_test(NAME ca_precompute.MissingSceneExitsWithMessage
  COMMAND sh -c "$<TARGET_FILE:ca-precompute> ${PROJECT_BINARY_DIR}/no-such-scene.json -o ${PROJECT_BINARY_DIR}/never.h5; echo exit=$? ; test ! -e ${PROJECT_BINARY_DIR}/never.h5 && echo no-output")
set_tests_properties(ca_precompute.MissingSceneExitsWithMessage PROPERTIES PASS_REGULAR_EXPRESSION
  "no-such-scene\\.json.*exit=1.*no-output")
# glTF models as geometry (common/scene/gltf_reader.h): a good one loads, bad ones end with
# the file and what is wrong, exit 1 (tests/common/gltf/).
add_test(NAME ca_precompute.GltfGeometryLoads
  COMMAND ca-precompute ${CMAKE_CURRENT_SOURCE_DIR}/common/gltf/triangle.json --dry-run)
set_tests_properties(ca_precompute.GltfGeometryLoads PROPERTIES PASS_REGULAR_EXPRESSION
  "patches +[0-9]+ +\\(area 0\\.5 m")
foreach(bad broken lines past-end no-buffer)
  add_test(NAME ca_precompute.BadGltf-${bad}
    COMMAND sh -c "$<TARGET_FILE:ca-precompute> ${CMAKE_CURRENT_SOURCE_DIR}/common/gltf/${bad}.json --dry-run; echo exit=$?")
endforeach()
set_tests_properties(ca_precompute.BadGltf-broken PROPERTIES PASS_REGULAR_EXPRESSION
  "broken\\.gltf: cannot read the glTF file: .*line 3, column 12.*exit=1")
set_tests_properties(ca_precompute.BadGltf-lines PROPERTIES PASS_REGULAR_EXPRESSION
  "lines\\.gltf: mesh \"floor\" \\(0\\), primitive 0: mode 1 \\(LINES\\) has no area.*exit=1")
set_tests_properties(ca_precompute.BadGltf-past-end PROPERTIES PASS_REGULAR_EXPRESSION
  "past-end\\.gltf: mesh \"floor\" \\(0\\), primitive 0: POSITION accessor 0 reaches byte 72 of buffer view 0, which has 36.*exit=1")
set_tests_properties(ca_precompute.BadGltf-no-buffer PROPERTIES PASS_REGULAR_EXPRESSION
  "no-buffer\\.gltf: cannot read the glTF file: .*missing\\.bin.*exit=1")
# ca-pathtrace's command line (docs/pathtrace.md): its CSV and images, and exit 1 for bad input.
set(ca_pt_dir ${PROJECT_BINARY_DIR}/test-output/pathtrace-cli)
add_test(NAME ca_pathtrace.WritesSensorCsvAndImages
  COMMAND sh -c "mkdir -p ${ca_pt_dir} && $<TARGET_FILE:ca-pathtrace> ${PROJECT_SOURCE_DIR}/examples/window-room/scene.json --quiet --samples 256 --sky 12 --date 2026-06-21 --time 15:00 --sensors ${ca_pt_dir}/s.csv --image ${ca_pt_dir}/i.hdr --size 32x20 --pixel-samples 2 && $<TARGET_FILE:ca-pathtrace> ${PROJECT_SOURCE_DIR}/examples/window-room/scene.json --quiet --view plan --image ${ca_pt_dir}/i.exr --size 16x16 --pixel-samples 1 && head -1 ${ca_pt_dir}/s.csv && head -c 10 ${ca_pt_dir}/i.hdr && echo && od -An -tx1 -N4 ${ca_pt_dir}/i.exr")
set_tests_properties(ca_pathtrace.WritesSensorCsvAndImages PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION
  "sensor,x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lx,stderr_lx.*#\\?RADIANCE.*76 2f 31 01")
add_test(NAME ca_pathtrace.UnknownMaterialExitsWithMessage
  COMMAND sh -c "$<TARGET_FILE:ca-pathtrace> ${PROJECT_SOURCE_DIR}/examples/window-room/scene.json --sensors ${ca_pt_dir}/never.csv --material nosuch=#ffffff; echo exit=$?; test ! -e ${ca_pt_dir}/never.csv && echo no-output")
set_tests_properties(ca_pathtrace.UnknownMaterialExitsWithMessage PROPERTIES PASS_REGULAR_EXPRESSION
  "no material \"nosuch\".*jamb.*exit=1.*no-output")
add_test(NAME ca_pathtrace.ProbesWithoutOutputExitWithMessage
  COMMAND sh -c "$<TARGET_FILE:ca-pathtrace> ${PROJECT_SOURCE_DIR}/examples/window-room/scene.json --probes p.csv; echo exit=$?")
set_tests_properties(ca_pathtrace.ProbesWithoutOutputExitWithMessage PROPERTIES PASS_REGULAR_EXPRESSION
  "--probes needs --probe-out.*exit=1")
add_test(NAME ca_eval.precompute_window_room
  COMMAND ca-precompute ${PROJECT_SOURCE_DIR}/examples/window-room/scene.json -q
          -o ${PROJECT_BINARY_DIR}/eval-test-window-room.h5 --preset draft --sky-level 3 --rays 16)
set_tests_properties(ca_eval.precompute_window_room PROPERTIES FIXTURES_SETUP eval_model)
add_test(NAME ca_eval.WritesCsvWithHeader
  COMMAND sh -c "$<TARGET_FILE:ca-eval> ${PROJECT_BINARY_DIR}/eval-test-window-room.h5 --material jamb=#ff8800 --sky 12 --date 2026-06-21 --time 15:00 --out ${PROJECT_BINARY_DIR}/eval-test.csv --sensors ${PROJECT_BINARY_DIR}/eval-test-sensors.csv && head -1 ${PROJECT_BINARY_DIR}/eval-test.csv && head -1 ${PROJECT_BINARY_DIR}/eval-test-sensors.csv")
set_tests_properties(ca_eval.WritesCsvWithHeader PROPERTIES FIXTURES_REQUIRED eval_model
  PASS_REGULAR_EXPRESSION "patch,material,area,cx,cy,cz,nx,ny,nz,E_r,E_g,E_b,illuminance_lx,B_r,B_g,B_b,luminance_cdm2.*sensor,x,y,z,nx,ny,nz,E_r,E_g,E_b,illuminance_lx")
add_test(NAME ca_eval.UnknownMaterialExitsWithMessage
  COMMAND sh -c "$<TARGET_FILE:ca-eval> ${PROJECT_BINARY_DIR}/eval-test-window-room.h5 --material nosuch=#ffffff; echo exit=$?")
set_tests_properties(ca_eval.UnknownMaterialExitsWithMessage PROPERTIES FIXTURES_REQUIRED eval_model
  PASS_REGULAR_EXPRESSION "no material \"nosuch\" in this file \\(materials: .*jamb.*exit=1")
# Calculation grids on the window room (docs/scene-format.md, "grids"): a test copy of the
# example with a 0.5 m grid on the work plane and sensors at three of its points.
add_test(NAME grids.precompute_window_room
  COMMAND ca-precompute ${CMAKE_CURRENT_SOURCE_DIR}/common/grid-window-room.json -q
          -o ${PROJECT_BINARY_DIR}/grid-window-room.h5 --preset draft --patch-size 0.5 --rays 64)
set_tests_properties(grids.precompute_window_room PROPERTIES FIXTURES_SETUP grid_model)
add_test(NAME grids.WindowRoom COMMAND common_tests --gtest_also_run_disabled_tests
  --gtest_filter=GridWindowRoom.*)
set_tests_properties(grids.WindowRoom PROPERTIES FIXTURES_REQUIRED grid_model)
# The grid planes from the command line and a script: the numbers printed as ca-eval prints them.
add_test(NAME ca_view.GridPlaneScreenshotPrintsTheNumbers
  COMMAND sh -c "mkdir -p ${PROJECT_BINARY_DIR}/test-output && $<TARGET_FILE:ca-view> ${PROJECT_BINARY_DIR}/grid-window-room.h5 --headless --size 80x50 --sky 1 --no-sun --grid-plane --grid-target 500 --screenshot ${PROJECT_BINARY_DIR}/test-output/grid-plane.png")
set_tests_properties(ca_view.GridPlaneScreenshotPrintsTheNumbers PROPERTIES FIXTURES_REQUIRED grid_model
  ENVIRONMENT "EGL_PLATFORM=surfaceless" PASS_REGULAR_EXPRESSION
  "ca-view: grid plane: E mean [0-9.]+ lx \\(min [0-9.]+, max [0-9.]+\\), U0 0\\.[0-9]+, [0-9.]+ % of the plane at >= 500 lx, DF mean [0-9.]+ % median")
add_test(NAME ca_view.ScriptGridsPrintsTheNumbers
  COMMAND sh -c "mkdir -p ${PROJECT_BINARY_DIR}/test-output && printf 'size 64x40\\nsky 1\\nsun off\\ngrids on\\nscreenshot ${PROJECT_BINARY_DIR}/test-output/grid-script.png\\n' > ${PROJECT_BINARY_DIR}/test-output/grid-script.txt && $<TARGET_FILE:ca-view> ${PROJECT_BINARY_DIR}/grid-window-room.h5 --headless --script ${PROJECT_BINARY_DIR}/test-output/grid-script.txt && test -s ${PROJECT_BINARY_DIR}/test-output/grid-script.png && echo drawn")
set_tests_properties(ca_view.ScriptGridsPrintsTheNumbers PROPERTIES FIXTURES_REQUIRED grid_model
  ENVIRONMENT "EGL_PLATFORM=surfaceless" PASS_REGULAR_EXPRESSION
  "grid plane: E mean [0-9.]+ lx .*DF mean [0-9.]+ % median.*drawn")
# The grids in the viewer and on the colour card (viewer/grid_overlay.h).
add_test(NAME grids.ViewerPlaneAndCard COMMAND viewer_tests --gtest_also_run_disabled_tests
  --gtest_filter=GridPlane.*)
set_tests_properties(grids.ViewerPlaneAndCard PROPERTIES FIXTURES_REQUIRED grid_model
  ENVIRONMENT "EGL_PLATFORM=surfaceless")
add_test(NAME ca_eval.GridsCsv
  COMMAND sh -c "$<TARGET_FILE:ca-eval> ${PROJECT_BINARY_DIR}/grid-window-room.h5 --sky 1 --no-sun --grids ${PROJECT_BINARY_DIR}/grid-test.csv --grid-target 500 && cat ${PROJECT_BINARY_DIR}/grid-test.csv")
set_tests_properties(ca_eval.GridsCsv PROPERTIES FIXTURES_REQUIRED grid_model
  PASS_REGULAR_EXPRESSION "grid plane: E mean [0-9.]+ lx \\(min [0-9.]+, max [0-9.]+\\), U0 0\\.[0-9]+, [0-9.]+ % of the plane at >= 500 lx, DF mean .*grid,columns,rows,points,E_mean_lx,E_min_lx,E_max_lx,U0,target_lx,points_at_target_pct,area_at_target_pct,DF_mean_pct,DF_median_pct\nplane,10,8,80,[0-9.]+,[0-9.]+,[0-9.]+,0\\.[0-9]+,500,[0-9.]+,[0-9.]+,[0-9.]+,[0-9.]+\n")
add_test(NAME ca_eval.GridsWithoutOvercastSkyLeaveDaylightFactorEmpty
  COMMAND sh -c "$<TARGET_FILE:ca-eval> ${PROJECT_BINARY_DIR}/grid-window-room.h5 --sky 12 --grids ${PROJECT_BINARY_DIR}/grid-test-clear.csv && tail -1 ${PROJECT_BINARY_DIR}/grid-test-clear.csv")
set_tests_properties(ca_eval.GridsWithoutOvercastSkyLeaveDaylightFactorEmpty PROPERTIES
  FIXTURES_REQUIRED grid_model PASS_REGULAR_EXPRESSION "no daylight factor: it needs the CIE overcast sky.*plane,10,8,80,[^\n]*,,\n")
add_test(NAME ca_eval.GridsOfModelWithoutGridsExitWithMessage
  COMMAND sh -c "rm -f ${PROJECT_BINARY_DIR}/never-grids.csv ${PROJECT_BINARY_DIR}/never-sensors.csv; $<TARGET_FILE:ca-eval> ${PROJECT_BINARY_DIR}/eval-test-window-room.h5 --sensors ${PROJECT_BINARY_DIR}/never-sensors.csv --grids ${PROJECT_BINARY_DIR}/never-grids.csv; echo exit=$?; test ! -e ${PROJECT_BINARY_DIR}/never-grids.csv && test ! -e ${PROJECT_BINARY_DIR}/never-sensors.csv && echo no-output")
set_tests_properties(ca_eval.GridsOfModelWithoutGridsExitWithMessage PROPERTIES FIXTURES_REQUIRED eval_model
  PASS_REGULAR_EXPRESSION "the model has no grids \\(scene.json \"grids\".*exit=1.*no-output")
add_test(NAME ca_eval.BadGridTargetExitsWithMessage
  COMMAND sh -c "$<TARGET_FILE:ca-eval> ${PROJECT_BINARY_DIR}/eval-test-window-room.h5 --grids ${PROJECT_BINARY_DIR}/never-grids.csv --grid-target 0; echo exit=$?")
set_tests_properties(ca_eval.BadGridTargetExitsWithMessage PROPERTIES FIXTURES_REQUIRED eval_model
  PASS_REGULAR_EXPRESSION "--grid-target: must be a positive illuminance in lx.*exit=1")

# IFC in (docs/ifc-import.md): the two-storey test building imports, precomputes and views with
# every space a room and every window glazing; broken files end with their line and exit 1,
# writing nothing.
set(ca_ifc_data ${CMAKE_CURRENT_SOURCE_DIR}/common/ifc)
set(ca_ifc_out ${PROJECT_BINARY_DIR}/test-output/ifc)
add_test(NAME ca_import_ifc.TwoStoreyBuildingImportsPrecomputesAndViews
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/common/ifc_building_test.sh $<TARGET_FILE:ca-import-ifc>
          $<TARGET_FILE:ca-precompute> $<TARGET_FILE:ca-view> $<TARGET_FILE:ca-eval>
          ${ca_ifc_data}/two-storey-mm.ifc
          ${ca_ifc_out}/building)
set_tests_properties(ca_import_ifc.TwoStoreyBuildingImportsPrecomputesAndViews PROPERTIES
  TIMEOUT 300 ENVIRONMENT "EGL_PLATFORM=surfaceless" PASS_REGULAR_EXPRESSION "ifc-building-ok")
# NAME FROM TO REGEX: the building with FROM replaced by TO must fail with REGEX and exit 1.
function(ca_bad_ifc_test name from to regex)
  set(d ${ca_ifc_out}/${name})
  add_test(NAME ca_import_ifc.${name}
    COMMAND sh -c "rm -rf ${d} && mkdir -p ${d} && sed '0,/${from}/s//${to}/' ${ca_ifc_data}/two-storey-mm.ifc > ${d}/bad.ifc && $<TARGET_FILE:ca-import-ifc> ${d}/bad.ifc -o ${d}/out; echo exit=$?; test ! -e ${d}/out/scene.json && echo nothing-written")
  set_tests_properties(ca_import_ifc.${name} PROPERTIES PASS_REGULAR_EXPRESSION
    "${regex}.*exit=1.*nothing-written")
endfunction()
ca_bad_ifc_test(SyntaxErrorNamesTheLine "SQUARE_METRE.)" "SQUARE_METRE."
  "bad.ifc:15: #8=IFCSIUNIT: ';' before its parentheses are closed")
ca_bad_ifc_test(MissingEntityNamesTheReference "((#7," "((#99999,"
  "bad.ifc:17: #10=IFCUNITASSIGNMENT refers to #99999, which the file does not define")
ca_bad_ifc_test(UnsupportedSchemaNamesIt "SCHEMA((.IFC4" "SCHEMA((\\x27IFC2X3"
  "bad.ifc:5: FILE_SCHEMA \"IFC2X3\" is not supported: only IFC4 files are read")

# A clone alone passes: nothing that builds, tests or runs refers to a path outside the repository.
add_test(NAME repo.NoPathsOutsideTheRepository
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo_paths_test.sh ${PROJECT_SOURCE_DIR})
# ... and the check itself catches such a path (a scratch tree with one offending test file;
# the path is printed in two halves so that this file does not trip the check).
add_test(NAME repo.PathCheckCatchesSharedFolder
  COMMAND sh -c "d=${PROJECT_BINARY_DIR}/test-output/repo-paths && rm -rf $d && mkdir -p $d/tests && printf '%s%s\\n' 'load(\"..' '/shared/scenes/x.obj\");' > $d/tests/x_test.cpp && bash ${CMAKE_CURRENT_SOURCE_DIR}/repo_paths_test.sh $d; echo exit=$?")
set_tests_properties(repo.PathCheckCatchesSharedFolder PROPERTIES PASS_REGULAR_EXPRESSION
  "x_test.cpp:1:.*exit=1")

# One way out of every tool (common/base/tool_main.h): --help 0, a bogus flag 1, bad input 1 with
# one message. The arguments after the executable give the tool bad input.
function(ca_exit_code_test name)
  add_test(NAME exit_codes.${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tool_exit_codes_test.sh ${name} $<TARGET_FILE:${name}>
            ${PROJECT_BINARY_DIR}/test-output/exit-codes/${name} ${ARGN})
  set_tests_properties(exit_codes.${name} PROPERTIES PASS_REGULAR_EXPRESSION
    "all exit codes as documented" ENVIRONMENT "EGL_PLATFORM=surfaceless;${ca_mpi_env}")
endfunction()
ca_exit_code_test(ca-eval @BAD_H5@)
ca_exit_code_test(ca-reference @BAD_H5@ --sky 3)
ca_exit_code_test(ca-precompute @BAD_JSON@ -o ${PROJECT_BINARY_DIR}/test-output/exit-codes/never.h5)
ca_exit_code_test(ca-sun --lat 50 --lon 11 --tz 1 --date 2026-13-40 --time 12:00)
ca_exit_code_test(ca-sky --type 16 --sun 30,180)
ca_exit_code_test(ca-examples ${PROJECT_BINARY_DIR}/test-output/exit-codes/examples
                  --cornell-source ${PROJECT_BINARY_DIR}/no-such-folder)
ca_exit_code_test(ca-view @BAD_H5@ --headless --screenshot ${PROJECT_BINARY_DIR}/test-output/exit-codes/never.png)
ca_exit_code_test(ca-calibrate-projector @BAD_JSON@ -o ${PROJECT_BINARY_DIR}/test-output/exit-codes/never-cal.json)
ca_exit_code_test(ca-pathtrace @BAD_JSON@ --sensors ${PROJECT_BINARY_DIR}/test-output/exit-codes/never.csv)
ca_exit_code_test(ca-import-ifc @BAD_JSON@ -o ${PROJECT_BINARY_DIR}/test-output/exit-codes/never-ifc)
if(CA_BUILD_BENCH)
  ca_exit_code_test(bench-eval-error @BAD_H5@)
  ca_exit_code_test(bench-viewer-latency @BAD_H5@)
  ca_exit_code_test(bench-edit-latency @BAD_H5@)
  ca_exit_code_test(bench-form-factors --bogus-alone --rays 0)
  ca_exit_code_test(bench-truth --scenes no-such-scene)
  ca_exit_code_test(bench-tradeoff --precompute ${PROJECT_BINARY_DIR}/no-such-tool --quick --out
                    ${PROJECT_BINARY_DIR}/test-output/exit-codes/tradeoff)
endif()

# Progress to a log file (not a terminal): plain lines, no carriage returns (precompute/progress.h).
add_test(NAME ca_precompute.ProgressToALogIsPlainLines
  COMMAND sh -c "mkdir -p ${PROJECT_BINARY_DIR}/test-output && $<TARGET_FILE:ca-precompute> ${PROJECT_SOURCE_DIR}/examples/furnace/scene.json --preset draft -o ${PROJECT_BINARY_DIR}/test-output/progress.h5 2> ${PROJECT_BINARY_DIR}/test-output/progress.log; echo exit=$? cr=$(tr -d -c '\\r' < ${PROJECT_BINARY_DIR}/test-output/progress.log | wc -c) done=$(grep -c 'done in' ${PROJECT_BINARY_DIR}/test-output/progress.log)")
set_tests_properties(ca_precompute.ProgressToALogIsPlainLines PROPERTIES PASS_REGULAR_EXPRESSION
  "exit=0 cr=0 done=[1-9]")
