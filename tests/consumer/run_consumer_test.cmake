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
