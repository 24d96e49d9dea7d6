# A C++ project using the installed fgrasp, as a user would (run by consumer_test.cmake).
cmake_minimum_required(VERSION 3.18)
project(fgrasp_consumer LANGUAGES CXX)

find_package(fgrasp CONFIG REQUIRED)
if(DEFINED FGRASP_EXPECTED_VERSION AND NOT fgrasp_VERSION VERSION_EQUAL FGRASP_EXPECTED_VERSION)
  message(FATAL_ERROR "found fgrasp ${fgrasp_VERSION}, expected ${FGRASP_EXPECTED_VERSION}")
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE fgrasp::core)
