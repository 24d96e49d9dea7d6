# ctest install_consumer: installs the build (component dev) into a fresh prefix under WORK_DIR,
# then configures, builds and runs tests/cpp/consumer against it.
# -D arguments: BUILD_DIR, CONFIG, SOURCE_DIR (the consumer), WORK_DIR, GENERATOR, CXX_COMPILER,
# Eigen3_DIR, Qhull_DIR (the dependencies the build used), VERSION (the one it must find).
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " command "${ARGN}")
    message(FATAL_ERROR "failed (${rc}): ${command}")
  endif()
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
run("${CMAKE_COMMAND}" --install "${BUILD_DIR}" --config "${CONFIG}" --prefix "${WORK_DIR}/prefix"
    --component dev)
run("${CMAKE_COMMAND}" -S "${SOURCE_DIR}" -B "${WORK_DIR}/build" -G "${GENERATOR}"
    "-DCMAKE_BUILD_TYPE=${CONFIG}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
    "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
    "-DEigen3_DIR=${Eigen3_DIR}" "-DQhull_DIR=${Qhull_DIR}" "-DFGRASP_EXPECTED_VERSION=${VERSION}")
run("${CMAKE_COMMAND}" --build "${WORK_DIR}/build" --config "${CONFIG}")
find_program(consumer consumer PATHS "${WORK_DIR}/build" "${WORK_DIR}/build/${CONFIG}"
             NO_DEFAULT_PATH REQUIRED)
run("${consumer}")
