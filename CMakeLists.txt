cmake_minimum_required(VERSION 3.20)
# The version is written once, in include/quadzip/version.h.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/quadzip/version.h" _qz_version_lines
     REGEX "^#define QUADZIP_VERSION_(MAJOR|MINOR|PATCH) ")
foreach(_qz_line IN LISTS _qz_version_lines)
  string(REGEX MATCH "QUADZIP_VERSION_([A-Z]+) ([0-9]+)" _ "${_qz_line}")
  set(_qz_version_${CMAKE_MATCH_1} "${CMAKE_MATCH_2}")
endforeach()
project(quadzip VERSION ${_qz_version_MAJOR}.${_qz_version_MINOR}.${_qz_version_PATCH} LANGUAGES CXX)

# Options ------------------------------------------------------------------------------------
# Built into another project (add_subdirectory), quadzip builds only its libraries unless asked.
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(QZ_TOP_LEVEL ON)
else()
  set(QZ_TOP_LEVEL OFF)
endif()
option(QZ_BUILD_TESTS "Build the GoogleTest suite" ${QZ_TOP_LEVEL})
option(QZ_BUILD_TOOLS "Build the quadzip command-line tool" ${QZ_TOP_LEVEL})
option(QZ_INSTALL "Install the libraries, headers, CMake package and tool" ${QZ_TOP_LEVEL})
option(QZ_BUILD_PYTHON "Build the Python extension in python/ (needs pybind11-dev)" OFF)
option(QZ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(QZ_WERROR "Treat warnings in quadzip's own code as errors" OFF)
option(QZ_BUILD_FUZZERS "Build libFuzzer targets (clang; implies AddressSanitizer + UBSan)" OFF)
set(QZ_CORPUS_DIR "${PROJECT_SOURCE_DIR}/../shared/corpus" CACHE PATH "Real test meshes")
set(QZ_TOOLS_DIR "${PROJECT_SOURCE_DIR}/../shared/tools" CACHE PATH "Independent checking scripts")

if(QZ_TOP_LEVEL)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release)
  endif()
endif()
include(GNUInstallDirs)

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
  src/connectivity/thesis_encoder.cpp
  src/connectivity/wrap_and_zip.cpp
  src/connectivity/thesis_stream.cpp
  src/connectivity/forward_encoder.cpp
  src/connectivity/face_list.cpp
  src/connectivity/forward_decoder.cpp
  src/entropy/rans.cpp
  src/geometry/anchors.cpp
  src/geometry/geometry_codec.cpp
  src/geometry/table_residuals.cpp
  src/geometry/manifold_check.cpp
  src/geometry/topology.cpp
  src/geometry/traversal.cpp
  src/mesh/topology_report.cpp
  src/mesh/quadify.cpp
  src/attributes/corner_attributes.cpp
  src/metadata/face_tags.cpp
  src/repair/edits.cpp
  src/repair/make_manifold.cpp
  src/repair/splits.cpp
  src/colors/vertex_colors.cpp
  src/planar/cdt.cpp
  src/planar/planar_codec.cpp
  src/stream/container.cpp
  src/stream/layout.cpp
  src/stream/optional_sections.cpp
  src/stream/optional_sections_decode.cpp
  src/stream/mesh_decoder.cpp
  src/stream/polygon_encoder.cpp
  src/chunks/partition.cpp
  src/chunks/stitch.cpp
  src/chunks/chunked_encoder.cpp
  src/chunks/part_coder.cpp
  src/chunks/chunked_decoder.cpp
  src/core/public_types.cpp
  src/encode.cpp
  src/decode.cpp
  src/stream_decoder.cpp
  src/part_encoder.cpp
  src/inspect.cpp
  src/thesis_export.cpp)
add_library(quadzip::quadzip ALIAS quadzip)
# Parts of a chunked stream encode and decode on threads of the library's own (core/parallel.h).
find_package(Threads REQUIRED)
target_link_libraries(quadzip PUBLIC Threads::Threads)
target_include_directories(quadzip
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_features(quadzip PUBLIC cxx_std_20)
# Float predictions must round identically on every machine: no fused multiply-add.
target_compile_options(quadzip PRIVATE ${QZ_WARNINGS} -ffp-contract=off)

if(QZ_BUILD_PYTHON)
  set_target_properties(quadzip PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into a shared module
endif()

# File formats (quadzip::io): consumes the public API only. ----------------------------------
add_library(quadzip_io io/read_obj.cpp io/write_obj.cpp io/ply.cpp io/files.cpp io/compare.cpp io/json.cpp
  io/stream_json.cpp)
add_library(quadzip::io ALIAS quadzip_io)
set_target_properties(quadzip_io PROPERTIES EXPORT_NAME io)
target_include_directories(quadzip_io
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/io/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(quadzip_io PUBLIC quadzip)
target_compile_options(quadzip_io PRIVATE ${QZ_WARNINGS})

if(QZ_BUILD_TOOLS)
  find_package(CLI11 REQUIRED)
  add_executable(quadzip_cli tools/quadzip/main.cpp tools/quadzip/batch.cpp tools/quadzip/memory_setup.cpp tools/quadzip/part_writers.cpp
                 tools/quadzip/ply_parts.cpp tools/quadzip/progress.cpp)
  set_target_properties(quadzip_cli PROPERTIES OUTPUT_NAME quadzip)
  target_link_libraries(quadzip_cli PRIVATE quadzip_io CLI11::CLI11 Threads::Threads)
  target_compile_options(quadzip_cli PRIVATE ${QZ_WARNINGS})
  if(QZ_INSTALL)
    install(TARGETS quadzip_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endif()

# The CMake package: find_package(quadzip 1.0 REQUIRED), then quadzip::quadzip, quadzip::io.
if(QZ_INSTALL)
  include(CMakePackageConfigHelpers)
  set(QZ_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/quadzip)
  install(TARGETS quadzip quadzip_io EXPORT quadzipTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/ io/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT quadzipTargets NAMESPACE quadzip:: DESTINATION ${QZ_CMAKE_DIR} FILE quadzipTargets.cmake)
  configure_package_config_file(cmake/quadzipConfig.cmake.in ${PROJECT_BINARY_DIR}/quadzipConfig.cmake
                                INSTALL_DESTINATION ${QZ_CMAKE_DIR})
  # Within a major version the API only grows (and the format only changes before a release).
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/quadzipConfigVersion.cmake
                                   COMPATIBILITY SameMajorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/quadzipConfig.cmake ${PROJECT_BINARY_DIR}/quadzipConfigVersion.cmake
          DESTINATION ${QZ_CMAKE_DIR})
endif()

if(QZ_BUILD_PYTHON)
  set_target_properties(quadzip_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
  add_subdirectory(python)
endif()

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
