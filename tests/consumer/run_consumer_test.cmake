# Installs the build into WORK_DIR/prefix, configures and builds examples/host-app
# against it with find_package(sortboth), then runs the host app.
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE "${WORK_DIR}")

function(run_step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${name}:\n${out}${err}")
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "consumer test step '${name}' failed (${result})")
  endif()
endfunction()

run_step(install ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix")
foreach(path bin/sortboth-render lib/cmake/sortboth/sortbothConfig.cmake lib/cmake/sortboth/sortbothConfigVersion.cmake
             lib/cmake/sortboth/SortbothShaders.cmake include/sortboth/renderer.hpp)
  if(NOT EXISTS "${WORK_DIR}/prefix/${path}")
    message(FATAL_ERROR "install is missing ${path}")
  endif()
endforeach()
run_step(configure ${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${WORK_DIR}/build" -G "${GENERATOR}"
         -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
run_step(build ${CMAKE_COMMAND} --build "${WORK_DIR}/build")
run_step(run "${WORK_DIR}/build/host-app" "${WORK_DIR}/host-app.png")
if(NOT EXISTS "${WORK_DIR}/host-app.png")
  message(FATAL_ERROR "host-app wrote no image")
endif()

# The distributed host app: built against the same install, run under mpirun on one
# cluster of two nodes with one camera.
run_step(configure-cluster-app ${CMAKE_COMMAND} -S "${CLUSTER_APP_DIR}" -B "${WORK_DIR}/cluster-build" -G "${GENERATOR}"
         -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
run_step(build-cluster-app ${CMAKE_COMMAND} --build "${WORK_DIR}/cluster-build")
file(WRITE "${WORK_DIR}/cameras.jsonl" "{\"azimuth\": 40, \"width\": 96, \"height\": 64, \"out\": \"${WORK_DIR}/cluster.png\"}\n")
execute_process(COMMAND ${MPIEXEC} --oversubscribe --bind-to none -np 3 "${WORK_DIR}/cluster-build/cluster-app" 1x2 20000
                INPUT_FILE "${WORK_DIR}/cameras.jsonl" RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
if(NOT result EQUAL 0 OR NOT EXISTS "${WORK_DIR}/cluster.png" OR NOT out MATCHES "\"bytes_to_display\":[1-9]")
  message(FATAL_ERROR "cluster-app failed (${result}):\n${out}${err}")
endif()
message(STATUS "cluster-app: ${out}")
