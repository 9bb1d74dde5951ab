add_library(sortboth SHARED
  src/image/image.cpp
  src/image/cpu_compositor.cpp
  src/io/atomic_file.cpp
  src/process/process_tuning.cpp
  src/process/shutdown_signals.cpp
  src/io/image_io.cpp
  src/io/frame_writer.cpp
  src/io/gltf_loader.cpp
  src/io/gltf_buffers.cpp
  src/io/gltf_draco.cpp
  src/io/gltf_pieces.cpp
  src/io/gltf_primitive.cpp
  src/io/gltf_schema_check.cpp
  src/io/molecule_loader.cpp
  src/io/model_loader.cpp
  src/scene/scene.cpp
  src/scene/camera.cpp
  src/scene/icosphere.cpp
  src/scene/spatial_groups.cpp
  src/scene/piece_groups.cpp
  src/scene/oriented_box.cpp
  src/scene/normals.cpp
  src/scene/molecule_geometry.cpp
  src/scene/builtin_molecule.cpp
  src/scene/memory_budget.cpp
  src/scene/bundled_molecule.cpp
  src/transport/in_process_transport.cpp
  src/transport/link_speed.cpp
  src/transport/message_header.cpp
  src/transport/recording_transport.cpp
  src/composite/layer_rows.cpp
  src/composite/active_pixels.cpp
  src/composite/schedule.cpp
  src/composite/strip_split.cpp
  src/composite/serial_schedule.cpp
  src/composite/direct_send_schedule.cpp
  src/composite/ilca_schedule.cpp
  src/composite/binary_swap_schedule.cpp
  src/composite/ring_schedule.cpp
  src/composite/radix_k_schedule.cpp
  src/composite/gpu_layer_compositor.cpp
  src/composite/merger_choice.cpp
  src/partition/equal_slabs.cpp
  src/partition/depth_slabs.cpp
  src/partition/screen_projection.cpp
  src/partition/screen_cost_map.cpp
  src/partition/partition_rate_tree.cpp
  src/partition/bisection.cpp
  src/partition/dpbp_cut.cpp
  src/partition/cut_search.cpp
  src/partition/dpbp_partitioner.cpp
  src/partition/dpbp_gpu_partitioner.cpp
  src/partition/static_partitioner.cpp
  src/partition/interleaved_partitioner.cpp
  src/partition/median_cut_partitioner.cpp
  src/partition/mahd_partitioner.cpp
  src/partition/partitioner.cpp
  src/partition/partitioner_registry.cpp
  src/partition/cost_calibration.cpp
  src/partition/dpbp_device_choice.cpp
  src/vk/validation_log.cpp
  src/vk/instance.cpp
  src/vk/physical_device_choice.cpp
  src/vk/vulkan_device.cpp
  src/vk/memory.cpp
  src/vk/command_submission.cpp
  src/vk/compute_kernel.cpp
  src/render/mesh_pipeline.cpp
  src/render/frame_targets.cpp
  src/render/group_culling.cpp
  src/render/triangle_culling.cpp
  src/render/renderer.cpp
  src/pipeline/cluster_layout.cpp
  src/pipeline/assignments.cpp
  src/pipeline/data_placement.cpp
  src/pipeline/slab_shares.cpp
  src/pipeline/response_shares.cpp
  src/pipeline/frame_messages.cpp
  src/pipeline/display_tiles.cpp
  src/pipeline/frame_stats.cpp
  src/pipeline/owner_overlay.cpp
  src/pipeline/client_role.cpp
  src/pipeline/head_role.cpp
  src/pipeline/node_role.cpp
  src/pipeline/cluster_renderer.cpp
  src/virtual_cluster/network_model.cpp
  src/virtual_cluster/timeline.cpp
  src/virtual_cluster/trace_replay.cpp
  src/virtual_cluster/tracing_transport.cpp
  src/virtual_cluster/virtual_cluster.cpp
  src/planning/performance_model.cpp
  src/planning/layout_planner.cpp
)
add_library(sortboth::sortboth ALIAS sortboth)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # Debian's gemmi headers do not compile as C++20 with clang 14 and libstdc++ 12 (a
  # vector of a type still incomplete at that point); that one file is C++17 there.
  set_source_files_properties(src/io/molecule_loader.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17;-Wno-c++20-designator")
endif()

# The bundled default molecule as a raw string literal (re-generated when the file changes).
set(bundled_pdb ${CMAKE_CURRENT_SOURCE_DIR}/data/1hpv.pdb)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${bundled_pdb})
file(READ ${bundled_pdb} bundled_pdb_text)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/bundled_1hpv.inc
     "constexpr const char* kBundled1hpv = R\"sbpdb(${bundled_pdb_text})sbpdb\";\n")
# The built-in lavapipe performance model is the committed fit (scripts/make-results):
# no copy of its numbers to go stale.
set(builtin_model ${PROJECT_SOURCE_DIR}/results/model_modern.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${builtin_model})
file(READ ${builtin_model} builtin_model_text)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_model.inc
     "constexpr const char* kBuiltinModelJson = R\"sbmodel(${builtin_model_text})sbmodel\";\n")
set_target_properties(sortboth PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME sortboth)

target_include_directories(sortboth
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/src
    ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_features(sortboth PUBLIC cxx_std_20)
# glm is in public headers (camera, scene); everything else stays private.
target_compile_definitions(sortboth PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS)
pkg_check_modules(Lz4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(Zstd REQUIRED IMPORTED_TARGET libzstd)
target_link_libraries(sortboth
  PUBLIC glm::glm
  PRIVATE PkgConfig::Lz4 PkgConfig::Zstd Vulkan::Vulkan PkgConfig::OpenImageIO PkgConfig::Imath fmt::fmt TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json ZLIB::ZLIB draco::draco meshoptimizer::meshoptimizer
          $<BUILD_INTERFACE:sortboth_warnings>)

sortboth_compile_shaders(TARGET sortboth
  SOURCES
    ${PROJECT_SOURCE_DIR}/shaders/mesh.vert
    ${PROJECT_SOURCE_DIR}/shaders/mesh_slab.vert
    ${PROJECT_SOURCE_DIR}/shaders/mesh.frag
    ${PROJECT_SOURCE_DIR}/shaders/dpbp_setup.comp
    ${PROJECT_SOURCE_DIR}/shaders/dpbp_histogram.comp
    ${PROJECT_SOURCE_DIR}/shaders/dpbp_cut.comp
    ${PROJECT_SOURCE_DIR}/shaders/dpbp_assign.comp
    ${PROJECT_SOURCE_DIR}/shaders/dpbp_indirect.comp
    ${PROJECT_SOURCE_DIR}/shaders/dpbp_loads.comp
    ${PROJECT_SOURCE_DIR}/shaders/dpbp_feedback.comp
    ${PROJECT_SOURCE_DIR}/shaders/composite_over_rgba8.comp
    ${PROJECT_SOURCE_DIR}/shaders/composite_over_rgba16f.comp
    ${PROJECT_SOURCE_DIR}/shaders/composite_depth.comp
  INCLUDE_DIRS ${PROJECT_SOURCE_DIR}/shaders)

# The MPI transport: its own target, so the core library never depends on MPI.
find_package(MPI REQUIRED COMPONENTS CXX)
add_library(sortboth_mpi SHARED src/transport/mpi_transport.cpp)
add_library(sortboth::mpi ALIAS sortboth_mpi)
set_target_properties(sortboth_mpi PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR} EXPORT_NAME mpi)
target_include_directories(sortboth_mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sortboth_mpi PUBLIC sortboth PRIVATE MPI::MPI_CXX $<BUILD_INTERFACE:sortboth_warnings>)

# The live viewer (sortboth::live): its own target, so the core library needs neither
# Boost nor libturbojpeg. Boost.Beast and Asio are header-only.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(TurboJpeg REQUIRED IMPORTED_TARGET libturbojpeg)
pkg_check_modules(Stb REQUIRED IMPORTED_TARGET stb)
# The page and what it loads, as raw string literals (re-generated when a file changes).
set(live_page ${CMAKE_CURRENT_SOURCE_DIR}/src/live/page)
set(live_page_inc "")
foreach(entry index.html=kLiveIndexHtml live.js=kLiveJs live.css=kLiveCss vendor/chart.js-3.9.1/chart.min.js=kChartMinJs)
  string(REPLACE "=" ";" entry "${entry}")
  list(GET entry 0 file)
  list(GET entry 1 name)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${live_page}/${file})
  file(READ ${live_page}/${file} text)
  string(FIND "${text}" ")sbpage\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${file} contains the raw string delimiter )sbpage\"")
  endif()
  string(APPEND live_page_inc "constexpr const char* ${name} = R\"sbpage(${text})sbpage\";\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/live_page_assets.inc.new "${live_page_inc}")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/live_page_assets.inc.new ${CMAKE_CURRENT_BINARY_DIR}/generated/live_page_assets.inc COPYONLY)
add_library(sortboth_live SHARED src/live/web_server.cpp src/live/client_messages.cpp src/live/frame_encoding.cpp
  src/live/page_assets.cpp src/live/live_viewer.cpp)
add_library(sortboth::live ALIAS sortboth_live)
set_target_properties(sortboth_live PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR} EXPORT_NAME live)
target_include_directories(sortboth_live PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(sortboth_live PUBLIC sortboth
  PRIVATE Boost::headers Threads::Threads PkgConfig::TurboJpeg PkgConfig::Stb nlohmann_json::nlohmann_json fmt::fmt
          $<BUILD_INTERFACE:sortboth_warnings>)

# --- install + package config ---------------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS sortboth sortboth_mpi sortboth_live EXPORT sortbothTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/sortboth DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/sortboth)
install(EXPORT sortbothTargets NAMESPACE sortboth:: DESTINATION ${config_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sortbothConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/sortbothConfig.cmake INSTALL_DESTINATION ${config_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sortbothConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/sortbothConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/sortbothConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/SortbothShaders.cmake
  DESTINATION ${config_dir})
