cmake_minimum_required(VERSION 3.20)
project(crackle VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Header-only C++20 discrete element method for bonded particles")

# Examples and benches are useless unoptimised: Release unless told otherwise.
# Only as the top-level project: a parent that add_subdirectory()s crackle keeps its own.
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CRACKLE_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(CRACKLE_BUILD_EXAMPLES "Build the example programs" ${PROJECT_IS_TOP_LEVEL})
option(CRACKLE_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(CRACKLE_INSTALL "Generate install rules" ${PROJECT_IS_TOP_LEVEL})
option(CRACKLE_OPENMP "Use OpenMP threads in the step loops" ON)

# Before the target: its INSTALL_INTERFACE include path reads CMAKE_INSTALL_INCLUDEDIR.
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
if(CRACKLE_OPENMP)
  find_package(OpenMP)
endif()

add_library(crackle INTERFACE)
add_library(crackle::crackle ALIAS crackle)
target_compile_features(crackle INTERFACE cxx_std_20)
target_include_directories(crackle INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(crackle INTERFACE Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json)
# Value-preserving floating-point flags: math functions need not set errno (crackle never reads
# it; sqrt then needs no branch to the library) and operations may be assumed not to trap
# (crackle never enables traps), which lets GCC vectorise the integrator's loops. Results are
# the same bits with or without them (docs/benchmarks.md, session 19).
target_compile_options(crackle INTERFACE $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-fno-math-errno -fno-trapping-math>)
# The shipped calibration (data/parameters) of a build from the source tree; an installed
# crackle has none and asks for the folder (specimen::default_parameters_dir).
target_compile_definitions(crackle INTERFACE $<BUILD_INTERFACE:CRACKLE_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data">)
# Recorded for the package config: an installed crackle needs OpenMP only if it was built with it.
set(CRACKLE_WITH_OPENMP OFF)
if(CRACKLE_OPENMP AND OpenMP_CXX_FOUND)
  target_link_libraries(crackle INTERFACE OpenMP::OpenMP_CXX)
  set(CRACKLE_WITH_OPENMP ON)
endif()

# Sweeps of cases (include/crackle/sweep/): their own target, so the core library needs no
# JSON or MPI. MPI is optional; without it every sweep runs as a local pool of processes.
find_package(nlohmann_json 3 QUIET)
find_package(MPI COMPONENTS CXX QUIET)
include(CMakeDependentOption)
cmake_dependent_option(CRACKLE_MPI "Let sweeps spread cases over MPI ranks" ON "MPI_CXX_FOUND" OFF)
if(nlohmann_json_FOUND)
  add_library(crackle_sweep INTERFACE)
  add_library(crackle::sweep ALIAS crackle_sweep)
  target_link_libraries(crackle_sweep INTERFACE crackle nlohmann_json::nlohmann_json)
  if(CRACKLE_MPI)
    target_link_libraries(crackle_sweep INTERFACE MPI::MPI_CXX)
    target_compile_definitions(crackle_sweep INTERFACE CRACKLE_WITH_MPI)
  endif()
endif()

# Warnings for our own targets only, not pushed onto downstream users.
add_library(crackle_warnings INTERFACE)
target_compile_options(crackle_warnings INTERFACE -Wall -Wextra -Wpedantic)

if(CRACKLE_INSTALL)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY include/crackle DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS crackle EXPORT crackleTargets)
  install(EXPORT crackleTargets NAMESPACE crackle:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/crackle)
  configure_package_config_file(cmake/crackleConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/crackleConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/crackle)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/crackleConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/crackleConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/crackleConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/crackle)
endif()

if(CRACKLE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(CRACKLE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(CRACKLE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
