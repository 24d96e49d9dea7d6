find_package(Catch2 2 CONFIG QUIET)
if(NOT Catch2_FOUND)
  message(FATAL_ERROR "The C++ tests need Catch2 (Debian: apt-get install catch2)")
endif()
find_package(CGAL CONFIG QUIET)
if(NOT CGAL_FOUND)
  message(FATAL_ERROR "The C++ tests need CGAL as an exact oracle (Debian: apt-get install libcgal-dev)")
endif()
include(Catch)

add_executable(fgrasp_tests
  main.cpp
  test_cone.cpp
  test_quality.cpp
  test_exact_oracle.cpp
  test_batch.cpp
  test_fast_quality.cpp
  test_degenerate.cpp
  test_mesh.cpp
  test_mesh_files.cpp
  test_mesh_queries.cpp
  test_mesh_walk.cpp
  test_gripper.cpp
)
target_link_libraries(fgrasp_tests PRIVATE fgrasp_core Catch2::Catch2 CGAL::CGAL)
# The fast path's internals (certificates, warm starts, Wolfe's algorithm) are private to the core;
# only the tests see them.
target_include_directories(fgrasp_tests PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
# Convex_hull_d is deprecated in favour of Triangulation, but it is the exact d-D hull we need.
target_compile_definitions(fgrasp_tests PRIVATE CGAL_NO_DEPRECATION_WARNINGS)
# CGAL's meshes for the mesh tests: FGRASP_CGAL_DATA from the environment, else Debian's
# libcgal-dev archive extracted into the build tree once; without either those tests skip.
set(FGRASP_CGAL_DATA "$ENV{FGRASP_CGAL_DATA}")
set(cgal_archive /usr/share/doc/libcgal-dev/data.tar.gz)
if(NOT FGRASP_CGAL_DATA AND EXISTS ${cgal_archive})
  set(FGRASP_CGAL_DATA ${CMAKE_CURRENT_BINARY_DIR}/cgal)
  if(NOT EXISTS ${FGRASP_CGAL_DATA}/data/meshes)
    file(ARCHIVE_EXTRACT INPUT ${cgal_archive} DESTINATION ${FGRASP_CGAL_DATA} PATTERNS data/meshes)
  endif()
endif()
if(FGRASP_CGAL_DATA)
  catch_discover_tests(fgrasp_tests PROPERTIES ENVIRONMENT "FGRASP_CGAL_DATA=${FGRASP_CGAL_DATA}")
else()
  catch_discover_tests(fgrasp_tests)
endif()

# The installed package: cmake --install (component dev) into a fresh prefix, then a consumer
# project that finds it with find_package(fgrasp CONFIG) and links fgrasp::core.
add_test(NAME install_consumer COMMAND ${CMAKE_COMMAND}
  "-DBUILD_DIR=${PROJECT_BINARY_DIR}" "-DCONFIG=$<CONFIG>"
  "-DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer"
  "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer" "-DGENERATOR=${CMAKE_GENERATOR}"
  "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}" "-DEigen3_DIR=${Eigen3_DIR}" "-DQhull_DIR=${Qhull_DIR}"
  "-DVERSION=${PROJECT_VERSION}" -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)
