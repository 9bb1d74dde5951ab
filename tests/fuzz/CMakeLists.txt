# libFuzzer targets: configured only with -DSORTBOTH_FUZZ=ON and clang (scripts/fuzz
# builds and runs them). The library itself is built with coverage and sanitizers then.
include(targets.cmake)
foreach(target ${SORTBOTH_FUZZ_TARGETS})
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/lib/src)
  target_link_libraries(fuzz_${target} PRIVATE sortboth::sortboth sortboth::live sortboth_cli_common)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
