# SIGTERM to a sweep's own pid (not its process group): the sweep passes it to its cases, each
# writes its last checkpoint and ends, the sweep writes "complete": false with the reason and
# exits 2, and no case runs on after it. A second sweep into the live folder is refused.
#   cmake -DEXE=<biaxial_envelope> -DWORK=<scratch> -P sweep_signal.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(out ${WORK}/out)
# Slower than --tiny's rate, so that the cases are still loading when the signal comes.
set(args --tiny --rate 5e-5 --workers 2 --threads 1 --checkpoint-every 300 --quiet --out ${out})
set(script [=[
"$0" "$@" > "$WORK/sweep.txt" 2>&1 & pid=$!
i=0
while [ ! -f "$WORK/out/s1_C1/checkpoint.bin" ] && [ $i -lt 4000 ]; do sleep 0.05; i=$((i + 1)); done
echo "sweep pid $pid"
"$0" "$@" > "$WORK/second.txt" 2>&1
echo "second exit $?"
kill -TERM $pid
wait $pid
echo "sweep exit $?"
sleep 0.5
# Any case process still running for this folder is an orphan.
for p in /proc/[0-9]*; do
  if tr '\0' ' ' < $p/cmdline 2>/dev/null | grep -q -- "--crackle-sweep-case.*$WORK/out/"; then echo "orphan ${p#/proc/}"; fi
done
]=])
set(ENV{WORK} ${WORK})
unset(ENV{OMP_WAIT_POLICY})
unset(ENV{GOMP_SPINCOUNT})
execute_process(COMMAND sh -c "${script}" ${EXE} ${args} OUTPUT_VARIABLE status TIMEOUT 400)
file(READ ${WORK}/sweep.txt said)
message("${status}\n${said}")
string(REGEX MATCH "sweep pid ([0-9]+)" _ "${status}")
file(READ ${WORK}/second.txt second)
if(NOT status MATCHES "second exit 1" OR NOT second MATCHES "in use by another run \\(pid ${CMAKE_MATCH_1} ")
  message(FATAL_ERROR "a second sweep into the live folder was not refused naming its pid:\n${second}")
endif()
if(NOT status MATCHES "sweep exit 2")
  message(FATAL_ERROR "the interrupted sweep did not exit 2")
endif()
if(status MATCHES "orphan")
  message(FATAL_ERROR "a case ran on after its sweep ended")
endif()
file(READ ${out}/summary.json summary)
if(NOT summary MATCHES "\"complete\": false" OR NOT summary MATCHES "interrupted by signal 15")
  message(FATAL_ERROR "the sweep's summary does not say it was interrupted:\n${summary}")
endif()
if(NOT said MATCHES "interrupted by signal 15")
  message(FATAL_ERROR "the sweep did not say why it stopped")
endif()
# The cases in flight (C1 and C2, two workers) wrote their last checkpoint; one may have ended
# on its own just before the signal.
set(interrupted 0)
foreach(c IN ITEMS s1_C1 s1_C2 s1_C3)
  if(EXISTS ${out}/${c}/summary.json)
    file(READ ${out}/${c}/summary.json case)
    if(case MATCHES "interrupted by a signal" AND EXISTS ${out}/${c}/checkpoint.bin)
      math(EXPR interrupted "${interrupted} + 1")
    endif()
  endif()
endforeach()
if(interrupted EQUAL 0)
  message(FATAL_ERROR "no case in flight wrote a last checkpoint")
endif()
if(EXISTS ${out}/RUNNING OR EXISTS ${out}/s1_C1/RUNNING OR EXISTS ${out}/s1_C2/RUNNING)
  message(FATAL_ERROR "a RUNNING marker was left by a sweep that ended on its own")
endif()
