# A program that uses an installed quadzip the way a user's project would.
cmake_minimum_required(VERSION 3.20)
project(quadzip_consumer LANGUAGES CXX)
find_package(quadzip 1.0 REQUIRED)
add_executable(consumer ../main.cpp)
target_link_libraries(consumer PRIVATE quadzip::quadzip quadzip::io)
