find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(quadzip_tests
  random_meshes.cpp
  test_opcodes.cpp
  test_parts.cpp
  test_part_encoder.cpp
  test_edge_table.cpp
  test_golden_vectors.cpp
  test_golden_files.cpp
  test_roundtrip.cpp
  test_corrupt.cpp
  test_obj.cpp
  test_topology.cpp
  test_geometry.cpp
  test_table_residuals.cpp
  test_quadify.cpp
  test_ply.cpp
  test_delaunay2d.cpp
  test_attributes.cpp
  test_metadata.cpp
  test_repair.cpp
  test_face_list.cpp
  test_splits.cpp
  test_traversal.cpp
  test_colors.cpp
  test_float_grid.cpp
  test_recency_ranks.cpp)
target_link_libraries(quadzip_tests PRIVATE quadzip_io GTest::gtest_main)
# White-box tests reach into the codec's internals (Edge Table, opcodes, encoder).
target_include_directories(quadzip_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(quadzip_tests PRIVATE
  QZ_CORPUS_DIR="${QZ_CORPUS_DIR}"
  QZ_DESIGN_DIR="${PROJECT_SOURCE_DIR}/../shared/design"
  QZ_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
gtest_discover_tests(quadzip_tests DISCOVERY_TIMEOUT 60)

if(QZ_BUILD_TOOLS)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh
           $<TARGET_FILE:quadzip_cli> ${QZ_TOOLS_DIR} ${PROJECT_SOURCE_DIR})
endif()

# The CMake package: an install consumed by find_package, and add_subdirectory of the tree.
# Sanitized builds pass their flags on, since the installed static libraries carry them.
if(QZ_SANITIZE)
  set(QZ_PACKAGE_FLAGS "-fsanitize=address,undefined")
endif()
add_test(NAME package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/test_package.sh
         ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} "${QZ_PACKAGE_FLAGS}")
set_tests_properties(package PROPERTIES TIMEOUT 600)
