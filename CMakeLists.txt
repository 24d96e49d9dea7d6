cmake_minimum_required(VERSION 3.18)
project(fgrasp VERSION 0.1.0 LANGUAGES CXX)
if(POLICY CMP0167)
  cmake_policy(SET CMP0167 NEW)  # CGAL finds Boost through its CMake config
  # CGAL's config resets policies to its own minimum version; this default reaches it there.
  set(CMAKE_POLICY_DEFAULT_CMP0167 NEW)
endif()

option(BUILD_PYTHON_BINDINGS "Build the fgrasp._core Python module" ON)
option(BUILD_TESTS "Build the C++ unit tests (ctest)" OFF)
option(BUILD_BENCHMARKS "Build the fgrasp_bench binary" OFF)
option(FGRASP_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()
if(FGRASP_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    message(FATAL_ERROR "FGRASP_SANITIZE needs GCC or Clang")
  endif()
  # Core, module, tests and bench alike; an undefined-behaviour report fails like a memory error.
  set(FGRASP_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_compile_options(${FGRASP_SANITIZE_FLAGS})
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 CONFIG QUIET)
if(NOT Eigen3_FOUND)
  message(FATAL_ERROR "fgrasp needs Eigen 3 (Debian: apt-get install libeigen3-dev)")
endif()
find_package(Qhull CONFIG QUIET)
if(NOT TARGET Qhull::qhull_r)
  message(FATAL_ERROR "fgrasp needs the reentrant qhull library libqhull_r (Debian: apt-get install libqhull-dev)")
endif()
# Meshes: CGAL's Surface_mesh, Polygon_mesh_processing and IO (GPL-3.0-or-later), header-only.
find_package(CGAL CONFIG QUIET)
if(NOT CGAL_FOUND)
  message(FATAL_ERROR "fgrasp needs CGAL for meshes (Debian: apt-get install libcgal-dev libgmp-dev libmpfr-dev)")
endif()
find_package(OpenMP COMPONENTS CXX)
if(NOT OpenMP_CXX_FOUND)
  message(WARNING "OpenMP not found: batches will run on one thread")
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

add_library(fgrasp_core STATIC
  cpp/src/affine_hull.cpp
  cpp/src/cone.cpp
  cpp/src/gradient.cpp
  cpp/src/grasp.cpp
  cpp/src/quality_qhull.cpp
  cpp/src/batch.cpp
  cpp/src/evaluate.cpp
  cpp/src/certificates.cpp
  cpp/src/fast_quality.cpp
  cpp/src/min_norm_point.cpp
  cpp/src/outside_quality.cpp
  cpp/src/polytope6.cpp
  cpp/src/sampling.cpp
  cpp/src/threshold.cpp
  cpp/src/tolerance.cpp
  cpp/src/mesh.cpp
  cpp/src/mesh_bvh.cpp
  cpp/src/mesh_io.cpp
  cpp/src/mesh_repair.cpp
  cpp/src/mesh_walk.cpp
  cpp/src/gripper.cpp
)
add_library(fgrasp::core ALIAS fgrasp_core)
if(FGRASP_SANITIZE)
  # Installed consumers too: Eigen allocates differently under AddressSanitizer, so a matrix the
  # core allocates must be freed by code compiled the same way.
  target_compile_options(fgrasp_core INTERFACE ${FGRASP_SANITIZE_FLAGS})
  target_link_options(fgrasp_core INTERFACE -fsanitize=address,undefined)
endif()
set_target_properties(fgrasp_core PROPERTIES EXPORT_NAME core)
target_include_directories(fgrasp_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(fgrasp_core PUBLIC cxx_std_17)  # the public headers need C++17
target_link_libraries(fgrasp_core
  PUBLIC Eigen3::Eigen $<TARGET_NAME_IF_EXISTS:OpenMP::OpenMP_CXX>
  PRIVATE Qhull::qhull_r CGAL::CGAL)
target_compile_options(fgrasp_core PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>)
# The watertight ray test needs a - b and b - a to round to exact negatives: no fused multiply-add.
set_source_files_properties(cpp/src/mesh_bvh.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>")

# The C++ package: find_package(fgrasp CONFIG) and target_link_libraries(... fgrasp::core).
# Everything here is install component "dev"; the wheel installs only "python" (the module).
set(FGRASP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/fgrasp)
set(FGRASP_WITH_OPENMP OFF)  # ON: the static library needs OpenMP at link time
if(OpenMP_CXX_FOUND)
  set(FGRASP_WITH_OPENMP ON)
endif()
install(TARGETS fgrasp_core EXPORT fgraspTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(DIRECTORY cpp/include/fgrasp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
install(EXPORT fgraspTargets NAMESPACE fgrasp:: DESTINATION ${FGRASP_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(cpp/cmake/fgraspConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/fgraspConfig.cmake INSTALL_DESTINATION ${FGRASP_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/fgraspConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/fgraspConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/fgraspConfigVersion.cmake
  DESTINATION ${FGRASP_CMAKE_DIR} COMPONENT dev)

if(BUILD_PYTHON_BINDINGS)
  find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core MODULE
    cpp/bindings/module.cpp
    cpp/bindings/quality.cpp
    cpp/bindings/sampling.cpp
    cpp/bindings/mesh.cpp
    cpp/bindings/gradient.cpp
    cpp/bindings/gripper.cpp
  )
  target_link_libraries(_core PRIVATE fgrasp_core)
  # The version has one home, project() above; pyproject.toml reads it from there too.
  target_compile_definitions(_core PRIVATE FGRASP_VERSION="${PROJECT_VERSION}")
  install(TARGETS _core LIBRARY DESTINATION fgrasp COMPONENT python)
endif()

if(BUILD_BENCHMARKS)
  add_executable(fgrasp_bench bench/fgrasp_bench.cpp)
  target_link_libraries(fgrasp_bench PRIVATE fgrasp_core)
  # Meshes against CGAL's own AABB tree in the same process.
  add_executable(fgrasp_bench_mesh bench/fgrasp_bench_mesh.cpp)
  target_link_libraries(fgrasp_bench_mesh PRIVATE fgrasp_core CGAL::CGAL)
  target_include_directories(fgrasp_bench_mesh PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
endif()

if(BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
