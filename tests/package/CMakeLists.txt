# A downstream project that uses crackle, the two ways README.md describes:
#   installed:  cmake -S tests/package -B b -DCMAKE_PREFIX_PATH=<crackle's install prefix>
#   vendored:   cmake -S tests/package -B b -DCRACKLE_SOURCE_DIR=<crackle's source tree>
# ctest runs both through run_package_test.cmake (tests package_find_package and
# package_add_subdirectory).
cmake_minimum_required(VERSION 3.20)
project(crackle_package_consumer LANGUAGES CXX)

set(CRACKLE_SOURCE_DIR "" CACHE PATH "crackle's source tree, to use it by add_subdirectory instead of find_package")
if(CRACKLE_SOURCE_DIR)
  add_subdirectory(${CRACKLE_SOURCE_DIR} crackle)
else()
  find_package(crackle REQUIRED)
  message(STATUS "crackle ${crackle_VERSION} from ${crackle_DIR} (OpenMP: ${crackle_WITH_OPENMP})")
endif()

add_executable(two_discs main.cpp)
target_link_libraries(two_discs PRIVATE crackle::crackle)
target_compile_options(two_discs PRIVATE -Wall -Wextra -Wpedantic)
