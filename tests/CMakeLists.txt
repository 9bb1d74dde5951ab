find_package(GTest REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)
include(GoogleTest)

add_library(sortboth_test_support STATIC support/image_expectations.cpp support/gltf_writer.cpp)
target_include_directories(sortboth_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sortboth_test_support PUBLIC sortboth::sortboth GTest::gtest GTest::gtest_main PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(sortboth_test_support PUBLIC SORTBOTH_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")

set(test_output ${CMAKE_CURRENT_BINARY_DIR}/test-output)
# Validation on, and lavapipe on one thread: ctest may run two test programs at once.
set(vulkan_env "SB_VALIDATION=1;LP_NUM_THREADS=0;SB_TEST_OUTPUT=${test_output}")

# unit: no Vulkan, no MPI.
add_executable(sortboth_unit_tests
  unit/image_test.cpp unit/image_io_test.cpp unit/scene_test.cpp unit/slabs_test.cpp unit/arguments_test.cpp
  unit/gltf_loader_test.cpp unit/molecule_loader_test.cpp unit/partition_test.cpp unit/composite_test.cpp unit/timeline_test.cpp unit/performance_model_test.cpp
  unit/render_feedback_test.cpp unit/frame_messages_test.cpp unit/gltf_extensions_test.cpp unit/display_tiles_test.cpp
  unit/message_trace_test.cpp)
target_link_libraries(sortboth_unit_tests PRIVATE sortboth_test_support sortboth_cli_common sortboth_warnings)
target_include_directories(sortboth_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)  # internal pieces (composite wire format)
gtest_discover_tests(sortboth_unit_tests TEST_PREFIX "unit." PROPERTIES LABELS unit ENVIRONMENT "SB_TEST_OUTPUT=${test_output}")

# unit: every fuzz target replays its kept regressions and seeds (tests/data/fuzz_regressions/<target>/)
# and the test data it was seeded from, without libFuzzer.
include(fuzz/targets.cmake)
set(fuzz_inputs_gltf data/gltf_khronos data/malformed_gltf)
set(fuzz_inputs_molecule data/molecules)
set(fuzz_inputs_camera_path data/camera_path.json data/camera_path_infinite.json)
foreach(target ${SORTBOTH_FUZZ_TARGETS})
  add_executable(fuzz_replay_${target} fuzz/fuzz_${target}.cpp fuzz/replay_main.cpp)
  target_include_directories(fuzz_replay_${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/lib/src)
  target_link_libraries(fuzz_replay_${target} PRIVATE sortboth::sortboth sortboth::live sortboth_cli_common)
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/data/fuzz_regressions/${target})
  foreach(input ${fuzz_inputs_${target}})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/${input})
  endforeach()
  add_test(NAME unit.fuzz_regressions.${target} COMMAND fuzz_replay_${target} ${inputs})
  set_tests_properties(unit.fuzz_regressions.${target} PROPERTIES LABELS unit TIMEOUT 120)
endforeach()

# unit: the docs against results/ and the tools' --help (scripts/check-docs), and a planted
# stale figure caught.
add_test(NAME unit.check_docs_catches_stale_figures
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/check-docs)
set_tests_properties(unit.check_docs_catches_stale_figures PROPERTIES LABELS unit TIMEOUT 300)

# vulkan: lavapipe with validation layers; any validation message fails the test.
add_executable(sortboth_vulkan_tests
  vulkan/render_basic_test.cpp vulkan/tiles_test.cpp vulkan/slabs_test.cpp vulkan/depth_composite_test.cpp
  vulkan/validation_test.cpp vulkan/compute_kernel_test.cpp vulkan/partition_gpu_test.cpp vulkan/sort_both_test.cpp
  vulkan/gpu_compositor_test.cpp vulkan/virtual_cluster_test.cpp vulkan/cluster_renderer_test.cpp vulkan/gltf_variants_render_test.cpp
  vulkan/distributed_data_test.cpp vulkan/response_feedback_test.cpp)
sortboth_compile_shaders(TARGET sortboth_vulkan_tests SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/vulkan/shaders/scale_add.comp)
target_include_directories(sortboth_vulkan_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)  # internal vk/ headers
target_link_libraries(sortboth_vulkan_tests PRIVATE sortboth_test_support Vulkan::Vulkan PkgConfig::Imath sortboth_warnings)
gtest_discover_tests(sortboth_vulkan_tests TEST_PREFIX "vulkan." PROPERTIES LABELS vulkan ENVIRONMENT "${vulkan_env}")

add_executable(sortboth_cli_tests cli/render_cli_test.cpp)
target_link_libraries(sortboth_cli_tests PRIVATE sortboth_test_support sortboth_warnings)
target_compile_definitions(sortboth_cli_tests PRIVATE SORTBOTH_RENDER_EXE="$<TARGET_FILE:sortboth-render>")
add_dependencies(sortboth_cli_tests sortboth-render)
gtest_discover_tests(sortboth_cli_tests TEST_PREFIX "cli." PROPERTIES LABELS vulkan ENVIRONMENT "${vulkan_env}")

add_executable(sortboth_bench_cli_tests cli/bench_cli_test.cpp)
target_link_libraries(sortboth_bench_cli_tests PRIVATE sortboth_test_support nlohmann_json::nlohmann_json sortboth_warnings)
target_compile_definitions(sortboth_bench_cli_tests PRIVATE SORTBOTH_BENCH_EXE="$<TARGET_FILE:sortboth-bench>")
add_dependencies(sortboth_bench_cli_tests sortboth-bench)
gtest_discover_tests(sortboth_bench_cli_tests TEST_PREFIX "cli." PROPERTIES LABELS vulkan ENVIRONMENT "${vulkan_env}")

# consumer: install into a temporary prefix, build examples/host-app with
# find_package(sortboth) against it, and run it — the way a host application would.
add_test(NAME consumer.install_and_build_host_app
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/host-app
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCLUSTER_APP_DIR=${PROJECT_SOURCE_DIR}/examples/cluster-app
    -DMPIEXEC=${MPIEXEC_EXECUTABLE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)

# mpi: the viewer under mpirun against the single-process render, frame by frame.
set_tests_properties(consumer.install_and_build_host_app PROPERTIES LABELS "vulkan;consumer"
  ENVIRONMENT "${vulkan_env};OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1" TIMEOUT 600 RUN_SERIAL TRUE)
add_executable(compare_images tools/compare_images.cpp)
target_link_libraries(compare_images PRIVATE sortboth::sortboth)
set(mpi_env "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;LP_NUM_THREADS=0;SB_VALIDATION=0")
function(sortboth_viewer_test name np args)
  cmake_parse_arguments(T "" "EXPECT_FAILURE;EXIT_CODE;REFERENCE_ARGS;TOLERANCE;PREFIX" "" ${ARGN})
  add_test(NAME mpi.viewer.${name}
    COMMAND ${CMAKE_COMMAND} -DVIEWER=$<TARGET_FILE:sortboth-viewer> -DCOMPARE=$<TARGET_FILE:compare_images>
      -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DNP=${np} "-DARGS=${args}" -DFRAMES=2 -DEXPECT_FAILURE=${T_EXPECT_FAILURE} "-DREFERENCE_ARGS=${T_REFERENCE_ARGS}" "-DTOLERANCE=${T_TOLERANCE}" "-DPREFIX=${T_PREFIX}" -DEXIT_CODE=${T_EXIT_CODE}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/mpi-${name} -P ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run_viewer_test.cmake)
  set_tests_properties(mpi.viewer.${name} PROPERTIES LABELS mpi ENVIRONMENT "${mpi_env}" TIMEOUT 400 RUN_SERIAL TRUE)
endfunction()
sortboth_viewer_test(sort_both_2x2 5 "--layout 2x2 --mode sort-both --overlay")
sortboth_viewer_test(sort_both_uneven_2_3 6 "--layout 2,3 --mode sort-both --capability 1,2,1,1,3 --schedule radix-k")
sortboth_viewer_test(sort_first_4 5 "--layout 1x4 --mode sort-first --capability 1,2,3,1")
sortboth_viewer_test(sort_last_4 5 "--layout 4x1 --mode sort-last --schedule binary-swap")
sortboth_viewer_test(sort_last_4_dense 5 "--layout 4x1 --mode sort-last --sparse off")
sortboth_viewer_test(sort_both_2x2_zstd_display 5 "--layout 2x2 --mode sort-both --display-compression zstd")
sortboth_viewer_test(sort_first_4_raw_display 5 "--layout 1x4 --mode sort-first --display-compression none")
sortboth_viewer_test(sort_both_2x2_pipelined 5 "--layout 2x2 --mode sort-both --pipeline-depth 2 --overlay")
sortboth_viewer_test(sort_both_2x2_balanced_strips 5 "--layout 2x2 --mode sort-both --balanced-strips on --schedule direct-send")
sortboth_viewer_test(sort_last_depth_3 4 "--layout 1x3 --mode sort-last-depth --schedule direct-send")
sortboth_viewer_test(sort_both_2x3_keyframes 7 "--layout 2x3 --weights 1,2,1,2,1,1"
  REFERENCE_ARGS "--camera ${CMAKE_CURRENT_SOURCE_DIR}/data/camera_path.json")
sortboth_viewer_test(sort_both_molecule_file 5 "--layout 2x2"
  REFERENCE_ARGS "${CMAKE_CURRENT_SOURCE_DIR}/data/molecules/1hpv.pdb --detail 0")
# Translucent: slabs round per slab and again when composited (<= 2/255 here), and the
# single render's group sort disagrees with per-pixel depth at a few pixels
# (docs/exactness.md, "Translucent tolerance").
sortboth_viewer_test(sort_both_translucent_2x2 5 "--layout 2x2" REFERENCE_ARGS "--builtin translucent" TOLERANCE "2 0.003")
# Distributed data: each render rank holds (and, for molecules, tessellates) only its share.
sortboth_viewer_test(distributed_sort_both_depth_2x2 5 "--layout 2x2 --mode sort-both-depth --data distributed --pipeline-depth 2")
sortboth_viewer_test(distributed_sort_last_depth_3 4 "--layout 1x3 --mode sort-last-depth --data distributed --capability 1,2,1"
  REFERENCE_ARGS "${CMAKE_CURRENT_SOURCE_DIR}/data/molecules/1hpv.pdb --detail 1")
sortboth_viewer_test(distributed_layout_auto_4 5 "--layout auto --mode sort-both-depth --data distributed")
sortboth_viewer_test(distributed_sort_both 5 "--layout 2x2 --data distributed" EXIT_CODE 2 EXPECT_FAILURE "needs a depth mode")
sortboth_viewer_test(distributed_translucent 3 "--layout 1x2 --mode sort-last-depth --data distributed --builtin translucent"
  EXIT_CODE 2 EXPECT_FAILURE "needs an opaque scene")
# The planner picks the layout (K of 4 nodes); whatever it picks must still be exact.
sortboth_viewer_test(layout_auto_4 5 "--layout auto --network 2004")
sortboth_viewer_test(layout_auto_bad_calibration 3 "--layout auto --calibration /no/such/model.json" EXPECT_FAILURE "cannot read the performance model")
sortboth_viewer_test(wrong_world_size 4 "--layout 2x2" EXPECT_FAILURE "needs 5 ranks")
sortboth_viewer_test(balanced_strips_dense 5 "--layout 2x2 --balanced-strips on --sparse off" EXPECT_FAILURE "balanced strips need sparse pieces")
sortboth_viewer_test(bad_model 3 "/no/such/model.pdb --layout 1x2" EXPECT_FAILURE "no such file")
# Inputs checked before work starts: exit 2 and the message on every rank, nothing written.
sortboth_viewer_test(bad_out_pattern 3 "--layout 1x2 --out ${CMAKE_CURRENT_BINARY_DIR}/mpi-bad_out_pattern/x_%s.exr"
  EXIT_CODE 2 EXPECT_FAILURE "has a conversion other than %d")
sortboth_viewer_test(frame_beyond_device_limit 3 "--layout 1x2 --size 20000x100" EXIT_CODE 2 EXPECT_FAILURE "at most 16384 pixels")
sortboth_viewer_test(pipelined_live 3 "--layout 1x2 --pipeline-depth 2 --serve 8123" EXIT_CODE 2 EXPECT_FAILURE "leave out --pipeline-depth")
sortboth_viewer_test(radius_scale_negative 3 "--layout 1x2 --radius-scale -1" EXIT_CODE 2 EXPECT_FAILURE "not in range")
# Options the mode cannot honour are refused on every rank, not dropped.
sortboth_viewer_test(overlay_one_process 1 "--overlay" EXIT_CODE 2 EXPECT_FAILURE "--overlay shows which cluster and node")
sortboth_viewer_test(serve_with_stats 1 "--serve 0 --stats s.jsonl" EXIT_CODE 2 EXPECT_FAILURE "--stats: the batch sequence's options")
sortboth_viewer_test(serve_with_resume_2x2 5 "--layout 2x2 --serve 0 --resume --camera orbit" EXIT_CODE 2
  EXPECT_FAILURE "--resume, --camera: the batch sequence's options")
sortboth_viewer_test(keyframes_not_finite 3 "--layout 1x2 --camera ${CMAKE_CURRENT_SOURCE_DIR}/data/camera_path_infinite.json"
  EXIT_CODE 2 EXPECT_FAILURE "must be finite numbers")
if(NOT SORTBOTH_SANITIZE)  # a sanitizer's shadow memory does not start under an address-space limit
  # ulimit -v as a batch scheduler sets it: sizes and triangle counts that cannot fit.
  sortboth_viewer_test(frame_beyond_memory 3 "--layout 1x2 --size 16000x16000" PREFIX "/usr/bin/prlimit --as=3000000000"
    EXIT_CODE 2 EXPECT_FAILURE "frame's buffers need about 13.3 GB")
  sortboth_viewer_test(triangles_beyond_memory 3 "--layout 1x2 --builtin molecule --triangles 100000000" PREFIX "/usr/bin/prlimit --as=3000000000"
    EXIT_CODE 2 EXPECT_FAILURE "triangles need about")
endif()
add_test(NAME mpi.viewer.render_rank_killed
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/kill_rank_test.sh $<TARGET_FILE:sortboth-viewer> ${MPIEXEC_EXECUTABLE}
          ${CMAKE_CURRENT_BINARY_DIR}/mpi-killed)
set_tests_properties(mpi.viewer.render_rank_killed PROPERTIES LABELS mpi ENVIRONMENT "${mpi_env}" TIMEOUT 120 RUN_SERIAL TRUE)
add_test(NAME mpi.viewer.stats_add_up
  COMMAND ${CMAKE_COMMAND} -DVIEWER=$<TARGET_FILE:sortboth-viewer> -DMPIEXEC=${MPIEXEC_EXECUTABLE}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/mpi-stats -P ${CMAKE_CURRENT_SOURCE_DIR}/mpi/stats_test.cmake)
set_tests_properties(mpi.viewer.stats_add_up PROPERTIES LABELS mpi ENVIRONMENT "${mpi_env}" TIMEOUT 300 RUN_SERIAL TRUE)
add_test(NAME mpi.viewer.trace_replays_on_the_network_model
  COMMAND ${CMAKE_COMMAND} -DVIEWER=$<TARGET_FILE:sortboth-viewer> -DBENCH=$<TARGET_FILE:sortboth-bench> -DMPIEXEC=${MPIEXEC_EXECUTABLE}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/mpi-trace -P ${CMAKE_CURRENT_SOURCE_DIR}/mpi/trace_replay_test.cmake)
set_tests_properties(mpi.viewer.trace_replays_on_the_network_model PROPERTIES LABELS mpi ENVIRONMENT "${mpi_env}" TIMEOUT 300)
add_test(NAME mpi.cluster_app.cameras_and_sizes_from_stdin
  COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:sortboth-cluster-app> -DRENDER=$<TARGET_FILE:sortboth-render>
    -DCOMPARE=$<TARGET_FILE:compare_images> -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/mpi-cluster-app
    -P ${CMAKE_CURRENT_SOURCE_DIR}/mpi/cluster_app_test.cmake)
set_tests_properties(mpi.cluster_app.cameras_and_sizes_from_stdin PROPERTIES LABELS mpi ENVIRONMENT "${mpi_env}" TIMEOUT 300 RUN_SERIAL TRUE)
add_test(NAME mpi.cluster_app.idle_ranks_do_not_spin
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/idle_ranks_test.sh $<TARGET_FILE:sortboth-cluster-app> ${MPIEXEC_EXECUTABLE}
          ${CMAKE_CURRENT_BINARY_DIR}/mpi-idle)
set_tests_properties(mpi.cluster_app.idle_ranks_do_not_spin PROPERTIES LABELS mpi ENVIRONMENT "${mpi_env}" TIMEOUT 120 RUN_SERIAL TRUE)
add_executable(cluster_failure_program mpi/cluster_failure_main.cpp)
target_include_directories(cluster_failure_program PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cluster_failure_program PRIVATE sortboth::sortboth sortboth::mpi)
foreach(failing 0 2)
  add_test(NAME mpi.cluster.failure_on_rank_${failing}_reaches_every_rank
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:cluster_failure_program> -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DFAILING=${failing}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/mpi/cluster_failure_test.cmake)
  set_tests_properties(mpi.cluster.failure_on_rank_${failing}_reaches_every_rank PROPERTIES LABELS mpi ENVIRONMENT "${mpi_env}" TIMEOUT 90 RUN_SERIAL TRUE)
endforeach()
add_executable(mpi_transport_program mpi/transport_main.cpp)
target_link_libraries(mpi_transport_program PRIVATE sortboth::sortboth sortboth::mpi fmt::fmt)
add_test(NAME mpi.transport.payloads_order_and_mismatches
  COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe --bind-to none -np 3 $<TARGET_FILE:mpi_transport_program>)
set_tests_properties(mpi.transport.payloads_order_and_mismatches PROPERTIES LABELS mpi ENVIRONMENT "${mpi_env}" TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "transport: ok")
add_test(NAME mpi.viewer.resume_after_kill
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/resume_test.sh $<TARGET_FILE:sortboth-viewer> ${MPIEXEC_EXECUTABLE}
          $<TARGET_FILE:compare_images> ${CMAKE_CURRENT_BINARY_DIR}/mpi-resume)
set_tests_properties(mpi.viewer.resume_after_kill PROPERTIES LABELS mpi ENVIRONMENT "${mpi_env}" TIMEOUT 300 RUN_SERIAL TRUE)
add_test(NAME mpi.viewer.hung_rank_times_out
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/hung_rank_test.sh $<TARGET_FILE:sortboth-viewer> ${MPIEXEC_EXECUTABLE}
          ${CMAKE_CURRENT_BINARY_DIR}/mpi-hung)
set_tests_properties(mpi.viewer.hung_rank_times_out PROPERTIES LABELS mpi ENVIRONMENT "${mpi_env}" TIMEOUT 120 RUN_SERIAL TRUE)

# netlab: ranks in network namespaces over shaped TCP (scripts/netlab); skips without root or namespaces.
add_test(NAME netlab.viewer_2x2_equals_single_render
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netlab/viewer_over_netlab_test.sh ${PROJECT_SOURCE_DIR}/scripts/netlab
    $<TARGET_FILE:sortboth-viewer> $<TARGET_FILE:compare_images> ${CMAKE_CURRENT_BINARY_DIR}/netlab-viewer)
add_test(NAME netlab.lossy_and_cut_links
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netlab/faults_over_netlab_test.sh ${PROJECT_SOURCE_DIR}/scripts/netlab
    $<TARGET_FILE:sortboth-viewer> $<TARGET_FILE:compare_images> ${CMAKE_CURRENT_BINARY_DIR}/netlab-faults)
set_tests_properties(netlab.viewer_2x2_equals_single_render netlab.lossy_and_cut_links PROPERTIES LABELS netlab
  ENVIRONMENT "${mpi_env}" TIMEOUT 400 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

# The live viewer's pieces without a browser: message parsing, frame encoding, the web
# server against a Beast client, and LiveViewer's delivery rules with a stand-in renderer.
find_package(Boost 1.74 REQUIRED)
pkg_check_modules(TurboJpegTest REQUIRED IMPORTED_TARGET libturbojpeg)
pkg_check_modules(StbTest REQUIRED IMPORTED_TARGET stb)
add_executable(sortboth_live_tests live/client_messages_test.cpp live/web_server_test.cpp live/live_viewer_test.cpp)
target_link_libraries(sortboth_live_tests PRIVATE sortboth_test_support sortboth::live Boost::headers PkgConfig::TurboJpegTest PkgConfig::StbTest
  nlohmann_json::nlohmann_json sortboth_warnings)
target_include_directories(sortboth_live_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
gtest_discover_tests(sortboth_live_tests TEST_PREFIX "unit." PROPERTIES LABELS unit)

# The live viewer in headless Chromium (Debian's chromium, chromium-driver and
# python3-selenium); skipped with a message when they are missing.
find_program(SORTBOTH_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SORTBOTH_SYSTEM_PYTHON)
  set(live_test ${CMAKE_CURRENT_SOURCE_DIR}/browser/live_viewer_test.py --viewer $<TARGET_FILE:sortboth-viewer>
    --compare $<TARGET_FILE:compare_images>)
  add_test(NAME browser.live_viewer_single_process
    COMMAND ${SORTBOTH_SYSTEM_PYTHON} ${live_test} --workdir ${CMAKE_CURRENT_BINARY_DIR}/browser-single)
  add_test(NAME browser.live_viewer_mpi_2x2
    COMMAND ${SORTBOTH_SYSTEM_PYTHON} ${live_test} --workdir ${CMAKE_CURRENT_BINARY_DIR}/browser-mpi --layout 2x2
      -- ${MPIEXEC_EXECUTABLE} -np 5 --bind-to none)
  set_tests_properties(browser.live_viewer_single_process browser.live_viewer_mpi_2x2 PROPERTIES
    LABELS browser ENVIRONMENT "${mpi_env}" TIMEOUT 400 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
endif()
