# The examples run as a user would: bad input refused (non-zero exit, a message naming the
# option and its value), runs that miss their target exit 2, and a small good run whose folder
# is a finished run. Each bad-input case writes its row of docs/reliability.md
# (scripts/update-reliability-doc.sh).
set(CRACKLE_ROWS ${CMAKE_BINARY_DIR}/reliability_rows)
set(CRACKLE_WORK ${CMAKE_BINARY_DIR}/example_tests)

# crackle_example_test(<name> <target> EXIT <code|nonzero> EXPECT <texts>... ARGS <args>...
#                      [SETUP <kind>] [SUMMARY <keys>...] [FILES <paths>...] [MUST_EXIST <paths>...] [NO_ROW]
#                      [SLOW] [TIMEOUT <s>])
# SLOW: a run over 30 s, labelled slow (left out of the quick loop, ctest -LE slow).
function(crackle_example_test name target)
  cmake_parse_arguments(T "NO_ROW;SLOW" "EXIT;SETUP;TIMEOUT" "EXPECT;ARGS;SUMMARY;FILES;MUST_EXIST" ${ARGN})
  set(row ${CRACKLE_ROWS}/${name}.row)
  if(T_NO_ROW)
    set(row "")
  endif()
  add_test(NAME example_${name}
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:${target}> "-DARGS=${T_ARGS}" -DEXPECT_RC=${T_EXIT}
                   "-DEXPECT=${T_EXPECT}" -DSRC=${CMAKE_SOURCE_DIR} -DWORK=${CRACKLE_WORK}/${name} -DROW=${row} -DSETUP=${T_SETUP}
                   "-DCHECK_SUMMARY=${T_SUMMARY}" "-DCHECK_FILES=${T_FILES}" "-DMUST_EXIST=${T_MUST_EXIST}" -DTIMEOUT=${T_TIMEOUT} -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_example.cmake)
  set(labels examples)
  if(row)
    list(APPEND labels bad_input)
    set_property(GLOBAL APPEND PROPERTY CRACKLE_ROW_TESTS ${name})
  endif()
  if(T_SLOW)
    list(APPEND labels slow)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  math(EXPR ctest_timeout "${T_TIMEOUT} + 60")
  set_tests_properties(example_${name} PROPERTIES LABELS "${labels}" TIMEOUT ${ctest_timeout})
endfunction()

# Runs that would measure nothing or never end: refused up front with the step estimate.
crackle_example_test(lattice_strain_tiny lattice_compression EXIT 1 EXPECT "--strain 1e-07" "steps"
                     ARGS --strain 1e-7 --out %WORK%/out)
crackle_example_test(lattice_velocity_16 lattice_compression EXIT 1 EXPECT "--velocity 16" "steps"
                     ARGS --velocity 16 --out %WORK%/out)
crackle_example_test(lattice_velocity_1e-12 lattice_compression EXIT 1 EXPECT "--velocity 1e-12" "over the limit"
                     ARGS --velocity 1e-12 --out %WORK%/out)
crackle_example_test(lattice_velocity_nan lattice_compression EXIT 1 EXPECT "--velocity" "nan"
                     ARGS --velocity nan --out %WORK%/out)
crackle_example_test(lattice_nx_negative lattice_compression EXIT 1 EXPECT "--nx" "-3"
                     ARGS --nx -3 --out %WORK%/out)
crackle_example_test(lattice_threads_zero lattice_compression EXIT 1 EXPECT "--threads" "0"
                     ARGS --threads 0 --out %WORK%/out)
crackle_example_test(lattice_unknown_option lattice_compression EXIT 1 EXPECT "--bogus"
                     ARGS --bogus 1 --out %WORK%/out)
crackle_example_test(lattice_too_fast lattice_compression EXIT 2 EXPECT "loaded too fast" "--velocity 0.05"
                     ARGS --nx 8 --ny 12 --velocity 5e-2 --quiet --out %WORK%/out)
crackle_example_test(custom_k_1e300 custom_bond_law EXIT 1 EXPECT "--k 1e+300" "over the limit"
                     ARGS --k 1e300 --out %WORK%/out)
crackle_example_test(custom_velocity_1e-20 custom_bond_law EXIT 1 EXPECT "--velocity 1e-20" "over the limit"
                     ARGS --velocity 1e-20 --out %WORK%/out)
crackle_example_test(custom_velocity_1e-12 custom_bond_law EXIT 1 EXPECT "--velocity 1e-12" "over the limit"
                     ARGS --velocity 1e-12 --out %WORK%/out)
crackle_example_test(custom_no_break custom_bond_law EXIT 2 EXPECT "did not break" "--max-strain 0.002"
                     ARGS --max-strain 2e-3 --out %WORK%/out)
# NaN and infinity: CLI11's own validators let them through.
foreach(opt IN ITEMS target-E target-nu target-strength elastic-rate strength-rate expected-strength-ratio gap-ratio)
  crackle_example_test(calibrate_${opt}_nan calibrate EXIT 1 EXPECT "--${opt}" "nan"
                       ARGS --${opt} nan --out %WORK%/out)
endforeach()
crackle_example_test(calibrate_target-E_inf calibrate EXIT 1 EXPECT "--target-E" "inf"
                     ARGS --target-E inf --out %WORK%/out)
crackle_example_test(calibrate_gap-ratio_2 calibrate EXIT 1 EXPECT "--gap-ratio" "2"
                     ARGS --gap-ratio 2 --out %WORK%/out)
# Parameters probed on another bonding than they were calibrated on: refused, naming both gaps.
crackle_example_test(calibrate_check_gap_mismatch calibrate EXIT 1 EXPECT "--gap-ratio 0.01" "0.05" "bond_gap_ratio"
                     ARGS --material fibre --size-um 10 --gap-ratio 0.01
                          --check-parameters ${CMAKE_SOURCE_DIR}/data/parameters/fibre.json --out %WORK%/out)
crackle_example_test(calibrate_rate_negative calibrate EXIT 1 EXPECT "--strength-rate" "-1"
                     ARGS --strength-rate -1 --out %WORK%/out)
# A sample too small to calibrate: exits 2 with the numbers, not 0 with a bond strength of 1e17 MPa.
crackle_example_test(calibrate_too_small calibrate EXIT 2 EXPECT "failed: calibration" "tolerance"
                     ARGS --size-um 4 --seed 2 --threads 1 --out %WORK%/out)
crackle_example_test(make_rve_size_1e4 make_rve EXIT 1 EXPECT "--size-um" "1e4"
                     ARGS --size-um 1e4 --out %WORK%/out)
crackle_example_test(make_rve_porosity_nan make_rve EXIT 1 EXPECT "--porosity" "nan"
                     ARGS --porosity nan --out %WORK%/out)
crackle_example_test(make_rve_porosity_0.5 make_rve EXIT 1 EXPECT "--porosity" "0.5"
                     ARGS --porosity 0.5 --out %WORK%/out)
crackle_example_test(make_specimen_size_1e4 make_specimen EXIT 1 EXPECT "--size-um" "1e4"
                     ARGS --size-um 1e4 --out %WORK%/out)
crackle_example_test(make_specimen_seed_negative make_specimen EXIT 1 EXPECT "--seed" "-1"
                     ARGS --seed -1 --out %WORK%/out)
# Folders: another run's unfinished output is refused; a user's own folder is never moved aside.
crackle_example_test(make_rve_unfinished_packing make_rve EXIT 1 EXPECT "not a finished run" "RUNNING"
                     SETUP unfinished_run ARGS --size-um 10 --packing %WORK%/unfinished/packing.csv --out %WORK%/out)
crackle_example_test(make_specimen_user_folder make_specimen EXIT 1 EXPECT "not empty" "%WORK%/user"
                     SETUP user_folder ARGS --size-um 10 --out %WORK%/user)

# RVE tests to failure: bad rates, sizes and strains refused; a run stopped short of failure exits 2.
crackle_example_test(compression_rate_nan transverse_compression EXIT 1 EXPECT "--strain-per-transit" "nan"
                     ARGS --strain-per-transit nan --out %WORK%/out)
crackle_example_test(compression_size_5 transverse_compression EXIT 1 EXPECT "--size-um" "5"
                     ARGS --size-um 5 --out %WORK%/out)
crackle_example_test(compression_maps_negative transverse_compression EXIT 1 EXPECT "--maps-at" "-0.01"
                     ARGS --maps-at -0.01 --out %WORK%/out)
crackle_example_test(compression_thread_use_bad transverse_compression EXIT 1 EXPECT "--thread-use" "sometimes"
                     ARGS --thread-use sometimes --out %WORK%/out)
crackle_example_test(shear_dt_factor_zero transverse_shear EXIT 1 EXPECT "--dt-factor" "0"
                     ARGS --dt-factor 0 --out %WORK%/out)
crackle_example_test(shear_fast_inf transverse_shear EXIT 1 EXPECT "--fast-per-transit" "inf"
                     ARGS --fast-per-transit inf --out %WORK%/out)
crackle_example_test(compression_not_failed transverse_compression EXIT 2 EXPECT "final failure" "--max-strain"
                     ARGS --size-um 15 --vf 0.4 --strain-per-transit 2e-4 --max-strain 0.004 --threads 1 --quiet
                          --out %WORK%/out)
# RVE materials (examples/support/materials.hpp): bad sigma_0 and parameter folders refused by name.
crackle_example_test(compression_sigma0_nan transverse_compression EXIT 1 EXPECT "--sigma0" "nan"
                     ARGS --sigma0 nan --out %WORK%/out)
crackle_example_test(shear_sigma0_negative transverse_shear EXIT 1 EXPECT "--sigma0" "-1"
                     ARGS --sigma0 -1 --out %WORK%/out)
crackle_example_test(compression_parameters_missing transverse_compression EXIT 1 EXPECT "--parameters" "%WORK%/none"
                     ARGS --parameters %WORK%/none --out %WORK%/out)
crackle_example_test(shear_parameters_unfinished transverse_shear EXIT 1 EXPECT "not a finished run" "%WORK%/unfinished"
                     SETUP unfinished_run ARGS --parameters %WORK%/unfinished --out %WORK%/out)

# One run per folder: a second run or a --resume into a live folder is refused naming its pid,
# and the live run's folder stays its own (examples/tests/one_run_per_folder.cmake).
add_test(NAME example_lattice_one_run_per_folder
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:lattice_compression> -DWORK=${CRACKLE_WORK}/one_run_per_folder
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/one_run_per_folder.cmake)
set_tests_properties(example_lattice_one_run_per_folder PROPERTIES LABELS examples TIMEOUT 300)
# An output folder that is or holds an input is refused before anything moves.
crackle_example_test(compression_out_is_parameters transverse_compression EXIT 1
                     EXPECT "--out %WORK%/params is the folder of --parameters" SETUP parameters_copy
                     MUST_EXIST %WORK%/params/matrix.json ARGS --parameters %WORK%/params --out %WORK%/params)
# Parameter files: a misspelt key, and a folder without the calibration run its summary names.
crackle_example_test(compression_parameters_typo transverse_compression EXIT 1 EXPECT "/fricton: unknown key"
                     SETUP parameters_typo ARGS --parameters %WORK%/params --out %WORK%/out)
crackle_example_test(compression_parameters_no_run_summary transverse_compression EXIT 1
                     EXPECT "/matrix_run names" "matrix.summary.json" SETUP parameters_no_run_summary
                     ARGS --parameters %WORK%/params --out %WORK%/out)
# A folder that cannot be made (its parent is a file): the paths and the reason, not a raw
# "filesystem error:" text.
crackle_example_test(lattice_out_under_a_file lattice_compression EXIT 1 EXPECT "cannot use '%WORK%/user/notes.txt/out'"
                     "Not a directory" SETUP user_folder ARGS --nx 8 --ny 12 --velocity 2e-2 --out %WORK%/user/notes.txt/out)
# Options that set the critical step are refused by name, not blamed on --velocity.
foreach(opt IN ITEMS radius density kn)
  crackle_example_test(lattice_${opt}_1e300 lattice_compression EXIT 1 EXPECT "--${opt}: value 1e300"
                       ARGS --${opt} 1e300 --out %WORK%/out)
endforeach()
# Numbers in decimal only: CLI11 alone read 0x10 as 16 and 010 as 8.
crackle_example_test(lattice_velocity_hex lattice_compression EXIT 1 EXPECT "--velocity: value 0x10"
                     ARGS --velocity 0x10 --out %WORK%/out)
crackle_example_test(lattice_nx_octal lattice_compression EXIT 1 EXPECT "--nx: value 010 is not a whole number"
                     ARGS --nx 010 --out %WORK%/out)
crackle_example_test(lattice_strain_trailing_text lattice_compression EXIT 1 EXPECT "--strain: value 0.01x"
                     ARGS --strain 0.01x --out %WORK%/out)
crackle_example_test(calibrate_target-E_1e300 calibrate EXIT 1 EXPECT "--target-E: value 1e300"
                     ARGS --target-E 1e300 --out %WORK%/out)
crackle_example_test(compression_damping_1 transverse_compression EXIT 1 EXPECT "--damping: value 1 "
                     ARGS --damping 1 --out %WORK%/out)
crackle_example_test(compression_sigma0_1e12 transverse_compression EXIT 1 EXPECT "--sigma0: value 1e12"
                     ARGS --sigma0 1e12 --out %WORK%/out)
# Failure criteria: strengths where a criterion is undefined are refused, naming why; never NaN cells.
crackle_example_test(criteria_yc_below_yt criteria EXIT 1 EXPECT "--yc 1e+07 is not above --yt 5e+07"
                     ARGS --yc 1e7 --yt 5e7)
crackle_example_test(criteria_yc_equal_yt criteria EXIT 1 EXPECT "is not above --yt" ARGS --yc 5e7 --yt 5e7)
crackle_example_test(criteria_no_envelope criteria EXIT 1 EXPECT "has no envelope at sigma22" ARGS --yc 6e7 --yt 5e7)
crackle_example_test(criteria_yc_1e300 criteria EXIT 1 EXPECT "--yc: value 1e300" ARGS --yc 1e300)
crackle_example_test(criteria_yt_1e-300 criteria EXIT 1 EXPECT "--yt: value 1e-300" ARGS --yt 1e-300)
crackle_example_test(criteria_p_0.9 criteria EXIT 1 EXPECT "--p: value 0.9 " "[0, 0.8]" ARGS --p 0.9)
crackle_example_test(criteria_p_1 criteria EXIT 1 EXPECT "--p: value 1 " "[0, 0.8]" ARGS --p 1)
crackle_example_test(criteria_yc_hex criteria EXIT 1 EXPECT "--yc: value 0x10" ARGS --yc 0x10)
crackle_example_test(criteria_phi_twice criteria EXIT 1 EXPECT "--phi-deg excludes --phi-from-p"
                     ARGS --phi-deg 10 --phi-from-p)
crackle_example_test(criteria_unknown_option criteria EXIT 1 EXPECT "--bogus" ARGS --bogus)
crackle_example_test(criteria_help criteria EXIT 0 EXPECT "[0, 0.8]" NO_ROW ARGS --help)
# Settings outside the convergence checks are said (and recorded: converged_settings false).
crackle_example_test(compression_unchecked_settings transverse_compression EXIT 2
                     EXPECT "note: --strain-per-transit 0.0002 is outside the convergence checks"
                            "note: --dt-factor 2 is outside"
                     ARGS --size-um 15 --vf 0.4 --strain-per-transit 2e-4 --dt-factor 2 --max-strain 0.004 --threads 1
                          --quiet --out %WORK%/out)

# The curve's resolution does not depend on --max-strain (examples/tests/record_step.cmake).
add_test(NAME example_compression_record_step
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:transverse_compression> -DWORK=${CRACKLE_WORK}/record_step
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/record_step.cmake)
set_tests_properties(example_compression_record_step PROPERTIES LABELS examples TIMEOUT 200)

# A good run: exit 0, the documented summary keys, complete: true, no marker left.
crackle_example_test(lattice_small lattice_compression EXIT 0 EXPECT "wrote" NO_ROW
                     SUMMARY E_Pa nu E_analytic_Pa nu_analytic E_error nu_error steps wall_s particles bonds dt_s
                             critical_dt_s quasi_static
                     ARGS --nx 8 --ny 12 --velocity 2e-2 --quiet --threads 1 --out %WORK%/out)

# --resume continues a run with the options it started with: nothing else may come with it.
crackle_example_test(lattice_resume_nothing lattice_compression EXIT 1 EXPECT "--resume" "arguments.txt"
                     ARGS --resume %WORK%/none)
crackle_example_test(lattice_resume_extra lattice_compression EXIT 1 EXPECT "--resume" "no other option"
                     ARGS --resume %WORK%/none --nx 8)

# Checkpoint and resume: killed with SIGKILL, continued, identical to an uninterrupted run.
# The lattice is killed at its first checkpoint (every 2000 steps, about 26 in the run).
add_test(NAME example_lattice_resume
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:lattice_compression> -DWORK=${CRACKLE_WORK}/lattice_resume
                 "-DARGS=--nx 16 --ny 32 --velocity 2e-3 --quiet --threads 1" -DEVERY=2000 -DFILES=stress_strain.csv
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/resume.cmake)
set_tests_properties(example_lattice_resume PROPERTIES LABELS "examples;checkpoint" TIMEOUT 180)
# A 15 um RVE in compression (about 20k load steps after a 45k-step release; the rate adaptive,
# switched at 0.11 % strain), killed once its fourth VTK frame (1.5 % strain) is written: past
# the 0.7 and 1.3 % maps and the switch, so the resumed run restores fired triggers (its
# frames.pvd lists the frames written before the kill) and the rate control's state.
add_test(NAME example_transverse_resume
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:transverse_compression> -DWORK=${CRACKLE_WORK}/transverse_resume
                 "-DARGS=--size-um 15 --vf 0.4 --strain-per-transit 2e-4 --fast-per-transit 1e-3 --frame-strain 0.005 --threads 1 --quiet"
                 -DEVERY=1000 -DKILL_WHEN=frames_000003.vtp "-DFILES=curve.csv;damage_counts.csv;frames.pvd"
                 "-DKEPT=\n--dt-factor\n0.8\n" -DSAME_SUMMARY=ON -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/resume.cmake)
set_tests_properties(example_transverse_resume PROPERTIES LABELS "examples;checkpoint" TIMEOUT 180)
# Shear: the edges and the normal servo resume (about 5k load steps; killed at 0.4 % strain).
add_test(NAME example_shear_resume
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:transverse_shear> -DWORK=${CRACKLE_WORK}/shear_resume
                 "-DARGS=--size-um 15 --vf 0.4 --strain-per-transit 2e-4 --frame-strain 0.002 --threads 1 --quiet"
                 -DEVERY=300 -DKILL_WHEN=frames_000002.vtp "-DFILES=curve.csv;damage_counts.csv;frames.pvd"
                 "-DKEPT=\n--dt-factor\n1\n" -DSAME_SUMMARY=ON -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/resume.cmake)
set_tests_properties(example_shear_resume PROPERTIES LABELS "examples;checkpoint" TIMEOUT 180)
# --resume of a folder no checkpointed run wrote, and bad --checkpoint-every, refused by name.
crackle_example_test(compression_resume_nothing transverse_compression EXIT 1 EXPECT "--resume" "arguments.txt"
                     ARGS --resume %WORK%/none)
crackle_example_test(shear_resume_extra transverse_shear EXIT 1 EXPECT "--resume" "no other option"
                     ARGS --resume %WORK%/none --size-um 15)
crackle_example_test(compression_checkpoint_negative transverse_compression EXIT 1 EXPECT "--checkpoint-every" "-5"
                     ARGS --checkpoint-every -5 --out %WORK%/out)
crackle_example_test(shear_checkpoint_nan transverse_shear EXIT 1 EXPECT "--checkpoint-every" "nan"
                     ARGS --checkpoint-every nan --out %WORK%/out)

# Small RVEs to final failure (15 um, V_f 0.4, a fast rate: seconds, not converged).
foreach(kind IN ITEMS compression shear)
  set(modulus E_Pa)
  if(kind STREQUAL "shear")
    set(modulus G_Pa)
  endif()
  crackle_example_test(transverse_${kind}_small transverse_${kind} EXIT 0 EXPECT "wrote" NO_ROW
                       SUMMARY strength_Pa strain_at_peak failure_strain ${modulus} crack_angle_deg debonds
                               matrix_cracks fibre_breaks particles steps dt_s strain_per_transit converged_settings wall_s
                               matrix_file fibre_file sigma0_Pa
                       ARGS --size-um 15 --vf 0.4 --strain-per-transit 2e-4 --frame-strain 0.01 --threads 1 --quiet
                            --out %WORK%/out)
endforeach()

# The failure envelope: bad settings refused by name; a tiny two-stage sweep (15 um RVEs #1-#2,
# C1-C3 then one path-A and one path-B point each) leaves every file and complete: true.
if(TARGET biaxial_envelope)
  crackle_example_test(envelope_rate_nan biaxial_envelope EXIT 1 EXPECT "--rate" "nan"
                       ARGS --rate nan --out %WORK%/out)
  crackle_example_test(envelope_path_a_rate_negative biaxial_envelope EXIT 1 EXPECT "--path-a-rate" "-1e-5"
                       ARGS --path-a-rate -1e-5 --out %WORK%/out)
  crackle_example_test(envelope_size_1e4 biaxial_envelope EXIT 1 EXPECT "--size-um" "1e4"
                       ARGS --size-um 1e4 --out %WORK%/out)
  crackle_example_test(envelope_quick_and_paper biaxial_envelope EXIT 1 EXPECT "--quick, --paper"
                       ARGS --quick --paper --out %WORK%/out)
  crackle_example_test(envelope_sigma0_inf biaxial_envelope EXIT 1 EXPECT "--sigma0" "inf"
                       ARGS --sigma0 inf --out %WORK%/out)
  crackle_example_test(envelope_out_is_parameters biaxial_envelope EXIT 1
                       EXPECT "--out %WORK%/params is the folder of --parameters" SETUP parameters_copy
                       MUST_EXIST %WORK%/params/matrix.json ARGS --tiny --parameters %WORK%/params --out %WORK%/params)
  # SIGTERM to the sweep's own pid: passed on, last checkpoints, complete: false, exit 2, no orphan.
  add_test(NAME example_envelope_sigterm
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:biaxial_envelope> -DWORK=${CRACKLE_WORK}/envelope_sigterm
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/sweep_signal.cmake)
  set_tests_properties(example_envelope_sigterm PROPERTIES LABELS "examples;checkpoint" TIMEOUT 460)
  crackle_example_test(envelope_parameters_unfinished biaxial_envelope EXIT 1 EXPECT "not a finished run"
                       "%WORK%/unfinished" SETUP unfinished_run ARGS --parameters %WORK%/unfinished --out %WORK%/out)
  # A case run by hand (the sweep's hidden flag) parses as a case: the passive-wait re-exec keeps
  # the flag (it once re-executed the rebuilt argv, which started the driver on the case's options).
  crackle_example_test(envelope_case_by_hand biaxial_envelope EXIT 1 EXPECT "unknown biaxial path 'sideways'" NO_ROW
                       ARGS --crackle-sweep-case --id s1_C9 --path sideways --out %WORK%/case)
  crackle_example_test(envelope_case_bad_drive biaxial_envelope EXIT 1 EXPECT "unknown proportional drive 'sideways'" NO_ROW
                       ARGS --crackle-sweep-case --id s1_P1 --path proportional --target -0.5 --proportional-drive sideways
                            --out %WORK%/case)
  # An envelope case as the sweep runs it, killed in flight and run again: it resumes from its
  # folder's checkpoints and ends with the summary of a run never stopped.
  function(crackle_envelope_resume_test name case_args)
    add_test(NAME example_${name}
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:biaxial_envelope> -DWORK=${CRACKLE_WORK}/${name}
                     "-DARGS=--crackle-sweep-case ${case_args} --fraction 0 --seed 1 --size-um 15 --dt-factor 2 --threads 1"
                     -DEVERY=2000 -DKILL_WHEN=checkpoint.bin -DFILES=curve.csv -DSAME_SUMMARY=ON -DRERUN=ON
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/resume.cmake)
    set_tests_properties(example_${name} PROPERTIES LABELS "examples;checkpoint" TIMEOUT 180)
  endfunction()
  # 15 um RVE #1, path B: servo-held compression to 20 MPa, then shear.
  crackle_envelope_resume_test(envelope_case_resume "--id s1_B1 --path path_b --target 20e6 --rate 2e-4")
  # A shear-driven proportional case: the ray servo's state (speed, edge stiffness, steps since
  # it was summed) travels in the checkpoint.
  crackle_envelope_resume_test(envelope_proportional_resume "--id s1_P1 --path proportional --target -0.75 --rate 1e-4")
  # Two RVEs (--seeds 2): each gets its own C1-C3 and its own points (test_envelope checks the
  # placement per seed); the criteria take the means. Slow: 28 s alone on two busy cores
  # (--workers 2), more beside other tests.
  crackle_example_test(envelope_tiny biaxial_envelope EXIT 0 EXPECT "10 of 10 cases" NO_ROW SLOW TIMEOUT 400
                       SUMMARY cases Yt_Pa Yc_Pa St_Pa wall_s matrix_file fibre_file sigma0_Pa converged_settings
                       FILES envelope.csv criteria.csv envelope.svg debonds.svg matrix_cracks.svg table.csv
                             s1_C1/summary.json s1_C1/curve.csv s1_C1/damage.svg s1_A0.3/curve.csv s1_B0.3/damage.svg
                             s2_C3/summary.json s2_B0.3/summary.json
                       ARGS --tiny --seeds 2 --workers 2 --quiet --out %WORK%/out)
  # Stage 3: proportional loading along the rays through the path-A and path-B points (paths.csv).
  # At 3e-5 per transit: at --tiny's 2e-4 the 15 um RVE's stress noise left the tension-side ray
  # 18 % off at the peak, which is reported as a failed case (test_biaxial covers the drives); on
  # the set bonded at 0.05 r (the default) 5e-5 left it 14.4 % off, 3e-5 7.1 % (held_tolerance 10 %).
  # Slow: 39 s alone on two cores.
  crackle_example_test(envelope_compare_paths biaxial_envelope EXIT 0 EXPECT "7 of 7 cases" NO_ROW SLOW TIMEOUT 400
                       SUMMARY cases paths_compared paths_radius_ratio_min paths_radius_ratio_max
                       FILES envelope.csv paths.csv s1_PA0.3/summary.json s1_PB0.3/curve.csv s1_PB0.3/damage.svg
                       ARGS --tiny --compare-paths --rate 3e-5 --workers 2 --quiet --out %WORK%/out)
endif()

# The RVE-size study (Fig 9): bad sizes, fractions and folders refused by name; one 25 um RVE
# (20 um holds no fibre layout at V_f 0.6) through the sweep leaves every file and complete: true.
if(TARGET rve_study)
  crackle_example_test(rve_study_sizes_nan rve_study EXIT 1 EXPECT "--sizes" "nan"
                       ARGS --sizes nan --out %WORK%/out)
  crackle_example_test(rve_study_sizes_5 rve_study EXIT 1 EXPECT "--sizes" "5"
                       ARGS --sizes 30 5 --out %WORK%/out)
  crackle_example_test(rve_study_vf_1 rve_study EXIT 1 EXPECT "--vf" "1"
                       ARGS --vf 1 --out %WORK%/out)
  crackle_example_test(rve_study_seeds_0 rve_study EXIT 1 EXPECT "--seeds" "0"
                       ARGS --seeds 0 --out %WORK%/out)
  crackle_example_test(rve_study_no_parameters rve_study EXIT 1 EXPECT "--parameters" "%WORK%/none"
                       ARGS --parameters %WORK%/none --out %WORK%/out)
  crackle_example_test(rve_study_seed_overflow rve_study EXIT 1 EXPECT "--seed 18446744073709551615 with --seeds 2"
                       ARGS --seed 18446744073709551615 --seeds 2 --out %WORK%/out)
  crackle_example_test(rve_study_out_holds_parameters rve_study EXIT 1 EXPECT "contains the folder of --parameters"
                       SETUP parameters_copy MUST_EXIST %WORK%/params/matrix.json
                       ARGS --sizes 25 --seeds 1 --parameters %WORK%/params --out %WORK%)
  crackle_example_test(rve_study_quick_and_paper rve_study EXIT 1 EXPECT "--quick and --paper"
                       ARGS --quick --paper --out %WORK%/out)
  crackle_example_test(rve_study_small rve_study EXIT 0 EXPECT "1 of 1 cases" "25 um (1 RVEs" NO_ROW TIMEOUT 200
                       SUMMARY cases finished vf wall_s
                       FILES elasticity.csv elasticity_by_size.csv fig9a_moduli.svg fig9b_poisson.svg table.csv
                             L25_s1/summary.json
                       ARGS --sizes 25 --seeds 1 --workers 1 --threads 1 --quiet --out %WORK%/out)
endif()

# docs/reliability.md's table from the rows above (after them: ctest -L bad_input, then this).
get_property(crackle_row_tests GLOBAL PROPERTY CRACKLE_ROW_TESTS)
list(TRANSFORM crackle_row_tests PREPEND example_ OUTPUT_VARIABLE crackle_row_test_names)
add_test(NAME example_reliability_table
         COMMAND ${CMAKE_COMMAND} -DROWS=${CRACKLE_ROWS} "-DNAMES=${crackle_row_tests}"
                 -DOUT=${CMAKE_BINARY_DIR}/reliability_table.md -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/reliability_table.cmake)
set_tests_properties(example_reliability_table PROPERTIES LABELS "examples;bad_input" DEPENDS "${crackle_row_test_names}")
