# A minimal host application, built against an installed sortboth.
cmake_minimum_required(VERSION 3.25)
project(sortboth_host_app LANGUAGES CXX)

find_package(sortboth 0.1 REQUIRED)

add_executable(host-app main.cpp)
target_link_libraries(host-app PRIVATE sortboth::sortboth)
# The package exports the shader compiler used by the library itself.
sortboth_compile_shaders(TARGET host-app SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/check.comp)
