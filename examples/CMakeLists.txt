# Command-line tools built on the library. examples/host-app is not built here: the
# consumer test builds it against the installed package, as a host app would.
add_library(sortboth_cli_common STATIC common/arguments.cpp common/model_arguments.cpp common/camera_path.cpp
  common/frame_sequence_report.cpp)
target_include_directories(sortboth_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sortboth_cli_common PUBLIC sortboth::sortboth CLI11::CLI11 PRIVATE nlohmann_json::nlohmann_json fmt::fmt sortboth_warnings)

add_executable(sortboth-render render/main.cpp)
target_link_libraries(sortboth-render PRIVATE sortboth_cli_common CLI11::CLI11 fmt::fmt sortboth_warnings)

add_executable(sortboth-bench bench/main.cpp bench/child_runs.cpp bench/render_bench.cpp bench/load_bench.cpp bench/groups_bench.cpp bench/partition_bench.cpp bench/calibrate_bench.cpp bench/composite_bench.cpp bench/synthetic_layer.cpp
  bench/virtual_runs.cpp bench/simulate_bench.cpp bench/plan_bench.cpp bench/replay_bench.cpp)
target_link_libraries(sortboth-bench PRIVATE sortboth_cli_common CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json sortboth_warnings)

add_executable(sortboth-viewer viewer/main.cpp viewer/viewer_options.cpp viewer/live_mode.cpp viewer/frame_sequence.cpp)
target_link_libraries(sortboth-viewer PRIVATE sortboth_cli_common sortboth::mpi sortboth::live CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json sortboth_warnings)

add_executable(sortboth-bench-mpi bench/mpi_composite_main.cpp bench/synthetic_layer.cpp bench/child_runs.cpp)
target_link_libraries(sortboth-bench-mpi PRIVATE sortboth_cli_common sortboth::mpi CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json sortboth_warnings)

# examples/cluster-app, built here for the mpi tests; the consumer test builds it again
# against the installed package.
add_executable(sortboth-cluster-app cluster-app/main.cpp)
target_link_libraries(sortboth-cluster-app PRIVATE sortboth::sortboth sortboth::mpi nlohmann_json::nlohmann_json sortboth_warnings)

install(TARGETS sortboth-render sortboth-bench sortboth-viewer sortboth-bench-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
