# Benchmarks: throughput (standard scene), micro_bench (Google Benchmark), stability
# (critical-step safety margin) and bare_kernel (the scene hand-written without crackle).
# Timings are meaningless unoptimised; the top level defaults to Release.
find_package(benchmark REQUIRED)
find_package(CLI11 REQUIRED)

option(CRACKLE_NATIVE "Compile the benchmarks with -march=native (bench targets only)" OFF)

if(CMAKE_BUILD_TYPE AND NOT CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$")
  message(WARNING "crackle bench: CMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}; timings need Release")
endif()

function(crackle_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE crackle_warnings)
  target_compile_features(${name} PRIVATE cxx_std_20)
  if(CRACKLE_NATIVE)
    target_compile_options(${name} PRIVATE -march=native)
  endif()
endfunction()

crackle_bench(throughput throughput.cpp)
target_link_libraries(throughput PRIVATE crackle::crackle CLI11::CLI11)

crackle_bench(micro_bench micro.cpp)
target_link_libraries(micro_bench PRIVATE crackle::crackle benchmark::benchmark)

crackle_bench(stability stability.cpp)
target_link_libraries(stability PRIVATE crackle::crackle CLI11::CLI11)

# No crackle: plain arrays only (CLI11 for its options).
crackle_bench(bare_kernel bare_kernel.cpp)
target_link_libraries(bare_kernel PRIVATE CLI11::CLI11)

# Time step / density scaling / loading rate against error (owned with the calibration).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/time_step_error.cpp)
  crackle_bench(time_step_error time_step_error.cpp)
  target_link_libraries(time_step_error PRIVATE crackle::crackle CLI11::CLI11)
endif()

# Specimen generation: radius-expansion packing + bonding of the 63 um matrix sample (time, VmHWM).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/packing.cpp)
  crackle_bench(packing packing.cpp)
  target_link_libraries(packing PRIVATE crackle::crackle CLI11::CLI11)
endif()

# RVE strength against loading rate and time step (docs/rve_experiments.md).
crackle_bench(rve_convergence rve_convergence.cpp)
target_link_libraries(rve_convergence PRIVATE crackle::crackle CLI11::CLI11)

# The three-law RVE composition (63 um RVE #1, shipped materials): steps/s, threads, phases (docs/benchmarks.md).
crackle_bench(rve_throughput rve_throughput.cpp)
target_link_libraries(rve_throughput PRIVATE crackle::crackle CLI11::CLI11)

# The same benchmarks against another copy of the headers (the engine before a change), for
# before/after in one run: -DCRACKLE_BASELINE_INCLUDE=DIR (DIR/crackle/...; e.g. extracted with
# `git archive <commit> include | tar -x -C build/baseline`).
set(CRACKLE_BASELINE_INCLUDE "" CACHE PATH "headers of the baseline engine for *_baseline bench targets")
# A baseline from before engine/pair_links.hpp (e1c5809 and older) needs the benches' copy of the
# step without the fused pass; turn this off for a newer baseline, or the copies differ by more
# than the change being measured.
option(CRACKLE_BASELINE_BEFORE_PAIR_LINKS "the baseline headers predate engine/pair_links.hpp" ON)
if(CRACKLE_BASELINE_INCLUDE)
  foreach(b throughput rve_throughput)
    crackle_bench(${b}_baseline ${b}.cpp)
    target_include_directories(${b}_baseline BEFORE PRIVATE ${CRACKLE_BASELINE_INCLUDE})
    if(CRACKLE_BASELINE_BEFORE_PAIR_LINKS)
      target_compile_definitions(${b}_baseline PRIVATE CRACKLE_BENCH_BASELINE)  # no engine API newer than it
    endif()
    target_link_libraries(${b}_baseline PRIVATE crackle::crackle CLI11::CLI11)
  endforeach()
endif()

# RVE strength against the modelling choices the paper leaves open (docs/modelling_choices.md).
crackle_bench(rve_choices rve_choices.cpp)
target_link_libraries(rve_choices PRIVATE crackle::crackle CLI11::CLI11)
