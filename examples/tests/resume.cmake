# A run killed with SIGKILL between checkpoints and continued with
# --resume DIR ends with the same FILES, byte for byte, as a run never stopped (and, with
# SAME_SUMMARY, the same summary.json but for its wall time and resume step); the killed folder
# is recognised as unfinished until then, and the summary says where it resumed.
#   cmake -DEXE=... -DWORK=... "-DARGS=..." -DEVERY=<steps> "-DFILES=<file>;..." [-DKILL_WHEN=<file>]
#         [-DSAME_SUMMARY=ON] [-DKEPT=<regex>] -P resume.cmake
# KILL_WHEN: a file of the run's folder whose appearance triggers the kill (default the
# first checkpoint), so that the kill comes past what the test wants checkpointed.
# RERUN=ON: the run is continued by running it again as it was (a sweep's case, which
# resumes from the checkpoints in its folder), not with --resume; no RUNNING marker then.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/reference ${WORK}/killed)  # a sweep's case writes into a folder made for it
# As a user runs it: no wait policy set, so the program re-executes itself once (examples/support/run.hpp).
unset(ENV{OMP_WAIT_POLICY})
unset(ENV{GOMP_SPINCOUNT})
separate_arguments(args UNIX_COMMAND "${ARGS}")
if(NOT KILL_WHEN)
  set(KILL_WHEN checkpoint.bin)
endif()
execute_process(COMMAND ${EXE} ${args} --out ${WORK}/reference RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "reference run failed: ${rc}")
endif()
# Killed with SIGKILL as soon as KILL_WHEN exists (polled, so a loaded machine cannot make the
# kill come before it).
set(kill [=[
"$0" "$@" & pid=$!
i=0
while [ ! -f "$KILL_WHEN" ] && [ $i -lt 2400 ]; do sleep 0.05; i=$((i + 1)); done
kill -KILL $pid
wait $pid
echo "exit $?"
]=])
set(ENV{KILL_WHEN} ${WORK}/killed/${KILL_WHEN})
execute_process(COMMAND sh -c "${kill}" ${EXE} ${args} --checkpoint-every ${EVERY} --out ${WORK}/killed
                OUTPUT_VARIABLE status)
if(NOT status MATCHES "exit 137" OR NOT EXISTS ${WORK}/killed/checkpoint.bin
   OR (NOT RERUN AND NOT EXISTS ${WORK}/killed/RUNNING))
  message(FATAL_ERROR "the run was not killed mid-run (${status}): no SIGKILL, checkpoint.bin or RUNNING marker")
endif()
# KEPT: what arguments.txt must hold besides the command line (the defaults it resolved to).
if(KEPT)
  file(READ ${WORK}/killed/arguments.txt kept)
  if(NOT kept MATCHES "${KEPT}")
    message(FATAL_ERROR "arguments.txt does not keep ${KEPT}:\n${kept}")
  endif()
endif()
set(again ${EXE} --resume ${WORK}/killed)
if(RERUN)
  set(again ${EXE} ${args} --checkpoint-every ${EVERY} --out ${WORK}/killed)
endif()
execute_process(COMMAND ${again} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "resume failed (${rc}): ${out}${err}")
endif()
file(READ ${WORK}/killed/summary.json summary)
if(NOT summary MATCHES "\"resumed_from_step\": [1-9][0-9]*" OR NOT summary MATCHES "\"complete\": true")
  message(FATAL_ERROR "the resumed run's summary does not say it resumed and completed:\n${summary}")
endif()
string(REGEX MATCH "\"resumed_from_step\": [0-9]+" resumed "${summary}")
foreach(f IN LISTS FILES)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/reference/${f} ${WORK}/killed/${f}
                  RESULT_VARIABLE diff)
  if(NOT diff EQUAL 0)
    message(FATAL_ERROR "the resumed run's ${f} differs from the uninterrupted run's")
  endif()
endforeach()
if(SAME_SUMMARY)
  foreach(run reference killed)
    file(STRINGS ${WORK}/${run}/summary.json lines_${run})
    list(FILTER lines_${run} EXCLUDE REGEX "\"(wall_s|resumed_from_step)\":")
  endforeach()
  if(NOT lines_reference STREQUAL lines_killed)
    message(FATAL_ERROR "the resumed run's summary.json differs from the uninterrupted run's:\n${lines_killed}\n"
                        "against\n${lines_reference}")
  endif()
endif()
message(STATUS "killed, resumed (${resumed}), identical")
