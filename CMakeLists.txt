cmake_minimum_required(VERSION 3.20)
project(quadzip VERSION 0.1.0 LANGUAGES CXX)

# Options ------------------------------------------------------------------------------------
option(QZ_BUILD_TESTS "Build the GoogleTest suite" ON)
option(QZ_BUILD_TOOLS "Build the quadzip command-line tool" ON)
option(QZ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(QZ_WERROR "Treat warnings in quadzip's own code as errors" OFF)
option(QZ_BUILD_FUZZERS "Build libFuzzer targets (clang; implies AddressSanitizer + UBSan)" OFF)
set(QZ_CORPUS_DIR "${CMAKE_SOURCE_DIR}/../shared/corpus" CACHE PATH "Real test meshes")
set(QZ_TOOLS_DIR "${CMAKE_SOURCE_DIR}/../shared/tools" CACHE PATH "Independent checking scripts")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(QZ_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(QZ_WERROR)
  list(APPEND QZ_WARNINGS -Werror)
endif()
if(QZ_SANITIZE OR QZ_BUILD_FUZZERS)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(QZ_BUILD_FUZZERS)
  # The checksum is skipped in fuzzing builds (and only there) so that mutations reach the
  # decoders instead of stopping at the CRC.
  add_compile_options(-fsanitize=fuzzer-no-link -DFUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)
endif()

# The library: codec, container, topology. No dependencies. --------------------------------
add_library(quadzip
  src/core/crc32.cpp
  src/connectivity/edge_table.cpp
  src/connectivity/encoder.cpp
  src/connectivity/decoder.cpp
  src/connectivity/stream_v1.cpp
  src/connectivity/forward_encoder.cpp
  src/connectivity/forward_decoder.cpp
  src/entropy/rans.cpp
  src/geometry/geometry_codec.cpp
  src/geometry/table_residuals.cpp
  src/geometry/manifold_check.cpp
  src/geometry/topology.cpp
  src/mesh/topology.cpp
  src/mesh/quadify.cpp
  src/attributes/corner_attributes.cpp
  src/metadata/face_tags.cpp
  src/repair/make_manifold.cpp
  src/colors/vertex_colors.cpp
  src/planar/cdt.cpp
  src/planar/planar_codec.cpp
  src/container.cpp
  src/quadzip.cpp)
add_library(quadzip::quadzip ALIAS quadzip)
target_include_directories(quadzip
  PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_SOURCE_DIR}/src)
# Float predictions must round identically on every machine: no fused multiply-add.
target_compile_options(quadzip PRIVATE ${QZ_WARNINGS} -ffp-contract=off)

# File formats: consumes the public API only. ------------------------------------------------
add_library(quadzip_io io/read_obj.cpp io/write_obj.cpp io/ply.cpp io/compare.cpp)
target_include_directories(quadzip_io PUBLIC ${CMAKE_SOURCE_DIR}/io)
target_link_libraries(quadzip_io PUBLIC quadzip)
target_compile_options(quadzip_io PRIVATE ${QZ_WARNINGS})

if(QZ_BUILD_TOOLS)
  find_package(CLI11 REQUIRED)
  add_executable(quadzip_cli tools/quadzip/main.cpp tools/quadzip/batch.cpp tools/quadzip/huge_pages.cpp tools/quadzip/progress.cpp)
  find_package(Threads REQUIRED)
  set_target_properties(quadzip_cli PROPERTIES OUTPUT_NAME quadzip)
  target_link_libraries(quadzip_cli PRIVATE quadzip_io CLI11::CLI11 Threads::Threads)
  target_compile_options(quadzip_cli PRIVATE ${QZ_WARNINGS})
  install(TARGETS quadzip_cli RUNTIME DESTINATION bin)
endif()

install(TARGETS quadzip EXPORT quadzipTargets ARCHIVE DESTINATION lib)
install(DIRECTORY include/ DESTINATION include)
install(EXPORT quadzipTargets NAMESPACE quadzip:: DESTINATION lib/cmake/quadzip
        FILE quadzipConfig.cmake)

if(QZ_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(fuzz)
endif()

# Benchmarks against peer codecs (Debian draco / libdraco-dev); never a library dependency.
option(QZ_BUILD_BENCH "Build the benchmarks in bench/ (needs libdraco-dev)" OFF)
if(QZ_BUILD_BENCH)
  add_subdirectory(bench)
endif()
