# A minimal distributed host application, built against an installed sortboth.
cmake_minimum_required(VERSION 3.25)
project(sortboth_cluster_app LANGUAGES CXX)

find_package(sortboth 0.1 REQUIRED)
find_package(nlohmann_json REQUIRED)

add_executable(cluster-app main.cpp)
target_link_libraries(cluster-app PRIVATE sortboth::sortboth sortboth::mpi nlohmann_json::nlohmann_json)
