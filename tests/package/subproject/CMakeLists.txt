# A project that builds quadzip from source inside its own tree (add_subdirectory): only the
# libraries are built (no GTest or CLI11 needed), and the same targets are there.
cmake_minimum_required(VERSION 3.20)
project(quadzip_subproject LANGUAGES CXX)
set(QUADZIP_SOURCE "" CACHE PATH "quadzip's source tree")
add_subdirectory(${QUADZIP_SOURCE} quadzip)
if(TARGET quadzip_tests OR TARGET quadzip_cli)
  message(FATAL_ERROR "add_subdirectory(quadzip) built its tests or tool without being asked")
endif()
add_executable(consumer ../main.cpp)
target_link_libraries(consumer PRIVATE quadzip::quadzip quadzip::io)
