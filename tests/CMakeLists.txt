find_package(doctest REQUIRED)

# One doctest main shared by all test programs.
add_library(crackle_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(crackle_doctest_main PUBLIC doctest::doctest crackle::crackle)

# Each tests/test_*.cpp is its own program, so a failing law test names itself in ctest.
file(GLOB CRACKLE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The sweep tests need the sweep target (nlohmann-json); they are left out without it.
if(NOT TARGET crackle_sweep)
  list(FILTER CRACKLE_TEST_SOURCES EXCLUDE REGEX "/test_sweep[^/]*$")
endif()
foreach(src IN LISTS CRACKLE_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE crackle_doctest_main crackle::crackle crackle_warnings doctest::doctest)
  add_test(NAME ${name} COMMAND ${name})
  # Passive waiting: ctest runs tests side by side, and a 2-thread test with libgomp's default
  # spinning then crawls (test_calibration_regression took 66 s instead of 2 in a loaded CI
  # rehearsal; docs/reliability.md, "OpenMP wait policy").
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "CRACKLE_TEST_OUT=${CMAKE_CURRENT_BINARY_DIR}/out;OMP_WAIT_POLICY=passive")
endforeach()
# The 3-minute convergence check starts first, so that ctest -j runs the rest beside it (a fresh
# build has no timings for ctest to order by). Cases over 30 s carry the label slow: the quick
# loop is `ctest --test-dir build -LE slow -j2`; scripts/run-tests.sh and CI run them all.
set_tests_properties(test_rve_convergence PROPERTIES COST 10000 LABELS slow)
# The named readings on a 30 um RVE, six runs to failure: about 30 s on one idle core.
set_tests_properties(test_fidelity_sets PROPERTIES COST 5000 LABELS slow)

# Sweep runner: a fake case program, a driver that sweeps over itself, and with MPI the
# same sweep under mpirun compared byte for byte with the local pool.
if(TARGET crackle_sweep)
  add_executable(sweep_fake_case sweep_fake_case.cpp)
  target_link_libraries(sweep_fake_case PRIVATE crackle::crackle crackle_warnings)
  add_executable(sweep_self_driver sweep_self_driver.cpp)
  target_link_libraries(sweep_self_driver PRIVATE crackle::sweep crackle_warnings)
  target_link_libraries(test_sweep PRIVATE crackle::sweep)
  target_compile_definitions(test_sweep PRIVATE CRACKLE_SWEEP_FAKE_CASE="$<TARGET_FILE:sweep_fake_case>")
  add_dependencies(test_sweep sweep_fake_case)
  add_test(NAME sweep_self_driver
           COMMAND ${CMAKE_COMMAND} -DDRIVER=$<TARGET_FILE:sweep_self_driver>
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/out/sweep_self_driver
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/sweep_compare.cmake)
  if(CRACKLE_MPI)
    add_test(NAME sweep_mpi
             COMMAND ${CMAKE_COMMAND} -DDRIVER=$<TARGET_FILE:sweep_self_driver>
                     -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/out/sweep_mpi
                     "-DMPIEXEC=${MPIEXEC_EXECUTABLE}"
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/sweep_compare.cmake)
    set_tests_properties(sweep_mpi PROPERTIES TIMEOUT 120)
  endif()
endif()

# Concept archetypes: compile-time checks only.
file(GLOB CRACKLE_STATIC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/static/*.cpp)
if(CRACKLE_STATIC_SOURCES)
  add_library(crackle_static_checks OBJECT ${CRACKLE_STATIC_SOURCES})
  target_link_libraries(crackle_static_checks PRIVATE crackle::crackle crackle_warnings)
endif()

# Misuse that must not compile (docs/architecture.md): each static/fail/*.cpp is a target left
# out of the build, which its ctest builds expecting the static_assert's sentence; the control
# (the same composition done right) must build, so a failure means the assert, not a typo.
set(CRACKLE_COMPILE_FAIL_EXPECT
  contact_law_without_neighbour_search "a contact law needs a neighbour search that finds pairs"
  law_not_modelling_the_concept "every law in Laws<...> must model crackle::PairLaw")
file(GLOB CRACKLE_FAIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/static/fail/*.cpp)
foreach(src IN LISTS CRACKLE_FAIL_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(compile_${name} EXCLUDE_FROM_ALL ${src})
  target_link_libraries(compile_${name} PRIVATE crackle::crackle crackle_warnings)
  add_test(NAME compile_${name}
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target compile_${name})
  list(FIND CRACKLE_COMPILE_FAIL_EXPECT ${name} at)
  if(at GREATER_EQUAL 0)
    math(EXPR at "${at} + 1")
    list(GET CRACKLE_COMPILE_FAIL_EXPECT ${at} expect)
    string(REPLACE "." "\\." expect "${expect}")
    set_tests_properties(compile_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${expect}" LABELS compile_fail)
  else()
    set_tests_properties(compile_${name} PROPERTIES LABELS compile_fail)
  endif()
endforeach()

# The build as a user sees it: a consumer project (tests/package) built against an install
# of this build tree (find_package), and against the source tree (add_subdirectory).
set(CRACKLE_PACKAGE_TEST_ARGS
  -DCRACKLE_SOURCE_DIR=${PROJECT_SOURCE_DIR}
  -DGENERATOR=${CMAKE_GENERATOR}
  -DCXX_COMPILER=${CMAKE_CXX_COMPILER})
if(CRACKLE_INSTALL)
  add_test(NAME package_find_package
           COMMAND ${CMAKE_COMMAND} -DMODE=find_package ${CRACKLE_PACKAGE_TEST_ARGS}
                   -DCRACKLE_BUILD_DIR=${PROJECT_BINARY_DIR}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package/find_package
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_package_test.cmake)
  set_tests_properties(package_find_package PROPERTIES LABELS package TIMEOUT 300)
endif()
add_test(NAME package_add_subdirectory
         COMMAND ${CMAKE_COMMAND} -DMODE=add_subdirectory ${CRACKLE_PACKAGE_TEST_ARGS}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package/add_subdirectory
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_package_test.cmake)
set_tests_properties(package_add_subdirectory PROPERTIES LABELS package TIMEOUT 300)

# Run time against error of the RVE loading settings (bench/rve_pareto.py, measured runs in
# bench/data/rve_pareto/): the shear default is on the Pareto front of its three errors; the
# compression default (1.11e-5 on true masses) is on the 63 um front of all three and
# on the 30 um strength front, but off the 30 um front of all three: there 1.11e-5 at dt 1 with
# density scaling reads the same in 20 % fewer steps (scaling reads 2.5-4.3 % high at 63 um only),
# recorded as a test that must fail (exit 3) until the data or the defaults change.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(pareto ${PROJECT_SOURCE_DIR}/bench/rve_pareto.py)
  set(pareto_data ${PROJECT_SOURCE_DIR}/bench/data/rve_pareto)
  add_test(NAME rve_pareto_shear_default_on_front
           COMMAND ${Python3_EXECUTABLE} ${pareto} ${pareto_data}/shear_30um.csv --default "1.11e-5 dt 1"
                   --require-default-on-front --md ${CMAKE_CURRENT_BINARY_DIR}/out/pareto_shear.md)
  add_test(NAME rve_pareto_compression_strength_default_on_front
           COMMAND ${Python3_EXECUTABLE} ${pareto} ${pareto_data}/compression_30um_s14.csv --default "1.11e-5 dt 0.8"
                   --reference "3.7e-6 dt 0.4" --errors strength --require-default-on-front
                   --md ${CMAKE_CURRENT_BINARY_DIR}/out/pareto_compression_strength.md)
  # Exit 3 (off the front), not any failure: a crash of the script must not pass.
  add_test(NAME rve_pareto_compression_all_errors_default_off_front
           COMMAND sh -c "\"$0\" \"$1\" \"$2\" --default '1.11e-5 dt 0.8' --reference '3.7e-6 dt 0.4' --require-default-on-front --md \"$3\"; test $? -eq 3"
                   ${Python3_EXECUTABLE} ${pareto} ${pareto_data}/compression_30um_s14.csv
                   ${CMAKE_CURRENT_BINARY_DIR}/out/pareto_compression.md)
  # 63 um RVE #1 against 3.7e-6 at dt 0.4 (3x slower, half the step): the default is
  # on the front of all three errors (failure strain 4.5 %, the slower runs' too; 3.33e-5 reads
  # it 14-21 % late), but off the strength-only front, recorded as a must-fail: every setting
  # from 3.33e-5 down reads the strength within 1.2-3.1 % of the reference, a scatter the rate
  # does not order (2e-5 at dt 1: 1.7 %; the default: 2.0 %).
  add_test(NAME rve_pareto_compression_63um_default_on_front
           COMMAND ${Python3_EXECUTABLE} ${pareto} ${pareto_data}/compression_63um.csv --default "1.11e-5 dt 0.8"
                   --reference "3.7e-6 dt 0.4" --require-default-on-front
                   --md ${CMAKE_CURRENT_BINARY_DIR}/out/pareto_compression_63um.md)
  # The fibre's seed-to-seed scatter (data/parameters/README.md): the shipped probe summaries
  # of 10 seeds a size and bond gap ratio are read and tabulated; every group must be whole.
  file(GLOB scatter_runs LIST_DIRECTORIES true ${PROJECT_SOURCE_DIR}/docs/results/fibre_seed_scatter/gap*/fibre*)
  add_test(NAME fibre_seed_scatter_table COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/seed_scatter.py ${scatter_runs})
  set_tests_properties(fibre_seed_scatter_table PROPERTIES
                       PASS_REGULAR_EXPRESSION "\\| 40 um \\| 0.01 \\| 10 \\|.*\\| 80 um \\| 0.05 \\| 10 \\|")
  # 63 um RVE #1 in pure shear against 3.7e-6 at dt 0.5 (3x slower, half the step).
  add_test(NAME rve_pareto_shear_63um_default_on_front
           COMMAND ${Python3_EXECUTABLE} ${pareto} ${pareto_data}/shear_63um.csv --default "1.11e-5 dt 1"
                   --reference "3.7e-6 dt 0.5" --require-default-on-front
                   --md ${CMAKE_CURRENT_BINARY_DIR}/out/pareto_shear_63um.md)
  add_test(NAME rve_pareto_compression_63um_strength_default_off_front
           COMMAND sh -c "\"$0\" \"$1\" \"$2\" --default '1.11e-5 dt 0.8' --reference '3.7e-6 dt 0.4' --errors strength --require-default-on-front --md \"$3\"; test $? -eq 3"
                   ${Python3_EXECUTABLE} ${pareto} ${pareto_data}/compression_63um.csv
                   ${CMAKE_CURRENT_BINARY_DIR}/out/pareto_compression_63um_strength.md)
  # On today's default (bonded at 0.05 r): 63 um RVE #1 against its 3x slower runs at
  # half the step (docs/results/gap0.05_63um/). The data files must be what their run folders give.
  set(g05 ${pareto_data}/gap0.05)
  set(g05_runs ${PROJECT_SOURCE_DIR}/docs/results/gap0.05_63um)
  add_test(NAME rve_pareto_gap0.05_compression_rows_from_runs
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/pareto_rows.py
                   ${g05_runs}/compression_rve1_rate3.7e-6_dt0.4 ${g05_runs}/compression_rve1
                   ${g05_runs}/pareto/tc_r3.33e-5_dt0.8 ${g05_runs}/pareto/tc_r2e-5_dt0.8 ${g05_runs}/pareto/tc_r2e-5_dt1
                   --check ${g05}/compression_63um.csv)
  add_test(NAME rve_pareto_gap0.05_shear_rows_from_runs
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/pareto_rows.py
                   ${g05_runs}/shear_rve1_rate3.7e-6_dt0.5 ${g05_runs}/shear_rve1_rate3.7e-6 ${g05_runs}/shear_rve1
                   ${g05_runs}/pareto/sh_r3.33e-5_dt1 ${g05_runs}/pareto/sh_r2e-5_dt1
                   --check ${g05}/shear_63um.csv)
  foreach(errors strength strength,modulus,failure_strain)
    string(REPLACE "," "_" tag ${errors})
    add_test(NAME rve_pareto_gap0.05_compression_63um_${tag}_default_on_front
             COMMAND ${Python3_EXECUTABLE} ${pareto} ${g05}/compression_63um.csv --default "1.11e-5 dt 0.8"
                     --reference "3.7e-6 dt 0.4" --errors ${errors} --require-default-on-front
                     --md ${CMAKE_CURRENT_BINARY_DIR}/out/pareto_gap0.05_compression_63um_${tag}.md)
  endforeach()
  add_test(NAME rve_pareto_gap0.05_shear_63um_strength_modulus_default_on_front
           COMMAND ${Python3_EXECUTABLE} ${pareto} ${g05}/shear_63um.csv --default "1.11e-5 dt 1"
                   --reference "3.7e-6 dt 0.5" --errors strength,modulus --require-default-on-front
                   --md ${CMAKE_CURRENT_BINARY_DIR}/out/pareto_gap0.05_shear_63um_strength_modulus.md)
  # A must-fail (exit 3): with the failure strain counted, 2e-5 at dt 1 ties the default's 3.6 %
  # in fewer steps. Both fail one record (1.33e-4 strain, 3.6 % of it) after the reference: the
  # failure strain is resolved to a record, so this is a tie at the resolution, not a ranking.
  add_test(NAME rve_pareto_gap0.05_shear_63um_all_errors_default_off_front
           COMMAND sh -c "\"$0\" \"$1\" \"$2\" --default '1.11e-5 dt 1' --reference '3.7e-6 dt 0.5' --require-default-on-front --md \"$3\"; test $? -eq 3"
                   ${Python3_EXECUTABLE} ${pareto} ${g05}/shear_63um.csv
                   ${CMAKE_CURRENT_BINARY_DIR}/out/pareto_gap0.05_shear_63um.md)
endif()
