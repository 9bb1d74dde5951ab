cmake_minimum_required(VERSION 3.25)
project(sortboth VERSION 0.1.0 DESCRIPTION "Sort-both distributed rendering on Vulkan" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SORTBOTH_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(SORTBOTH_BUILD_EXAMPLES "Build sortboth-render, sortboth-bench" ${PROJECT_IS_TOP_LEVEL})
option(SORTBOTH_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; the library gets coverage and sanitizers)" OFF)
if(SORTBOTH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SORTBOTH_FUZZ needs clang (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
                      -fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/tests/fuzz/sanitizer_ignorelist.txt)
  add_link_options(-fsanitize=address,undefined)
endif()

# Sanitizer builds (scripts/test --sanitize address,undefined | thread), in a build
# directory of their own.
set(SORTBOTH_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list for every target (address,undefined or thread)")
if(SORTBOTH_SANITIZE)
  add_compile_options(-fsanitize=${SORTBOTH_SANITIZE} -fno-omit-frame-pointer)
  if(SORTBOTH_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
  add_link_options(-fsanitize=${SORTBOTH_SANITIZE})
endif()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(SortbothShaders)

find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
# Debian's OpenImageIO and Imath CMake configs reference files that are not installed
# (opencv headers, Python bindings), so these two come through pkg-config instead.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OpenImageIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(Imath REQUIRED IMPORTED_TARGET Imath)
find_package(fmt REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)
find_package(draco REQUIRED)
find_package(meshoptimizer REQUIRED)

# Warnings for our own targets only; never exported.
add_library(sortboth_warnings INTERFACE)
target_compile_options(sortboth_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wno-missing-field-initializers)

set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

add_subdirectory(lib)
if(SORTBOTH_BUILD_EXAMPLES)
  find_package(CLI11 REQUIRED)
  add_subdirectory(examples)
endif()
if(SORTBOTH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SORTBOTH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
