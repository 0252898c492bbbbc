# One run per folder: while a run goes on in --out, a second run into it and a --resume of it
# are refused naming the live run's pid, and the first run's folder ends as that run alone wrote
# it (its arguments, its curve, its complete summary); after it ended, a rerun is welcome.
#   cmake -DEXE=<lattice_compression> -DWORK=<scratch> -P one_run_per_folder.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(out ${WORK}/conc)
set(first --nx 16 --ny 32 --velocity 5e-3 --strain 0.005 --quiet --threads 1 --out ${out})
set(script [=[
"$0" "$@" > "$WORK/first.txt" 2>&1 & pid=$!
i=0
while [ ! -f "$WORK/conc/arguments.txt" ] && [ $i -lt 2400 ]; do sleep 0.05; i=$((i + 1)); done
echo "first pid $pid"
"$0" --nx 8 --ny 12 --velocity 2e-2 --strain 0.01 --quiet --threads 1 --out "$WORK/conc" > "$WORK/second.txt" 2>&1
echo "second exit $?"
"$0" --resume "$WORK/conc" > "$WORK/resume.txt" 2>&1
echo "resume exit $?"
wait $pid
echo "first exit $?"
]=])
set(ENV{WORK} ${WORK})
execute_process(COMMAND sh -c "${script}" ${EXE} ${first} OUTPUT_VARIABLE status TIMEOUT 300)
file(READ ${WORK}/second.txt second)
file(READ ${WORK}/resume.txt resume)
message("${status}\nsecond: ${second}\nresume: ${resume}")
string(REGEX MATCH "first pid ([0-9]+)" _ "${status}")
set(pid ${CMAKE_MATCH_1})
if(NOT status MATCHES "second exit 1" OR NOT second MATCHES "in use by another run \\(pid ${pid} ")
  message(FATAL_ERROR "a second run into a live folder was not refused naming pid ${pid}")
endif()
if(NOT status MATCHES "resume exit 1" OR NOT resume MATCHES "in use by another run \\(pid ${pid} ")
  message(FATAL_ERROR "a --resume of a live folder was not refused naming pid ${pid}")
endif()
if(NOT status MATCHES "first exit 0")
  message(FATAL_ERROR "the first run did not end well")
endif()
file(READ ${out}/arguments.txt kept)
file(READ ${out}/summary.json summary)
if(NOT kept MATCHES "--strain\n0.005\n" OR NOT summary MATCHES "\"complete\": true" OR EXISTS ${out}.previous
   OR EXISTS ${out}/RUNNING)
  message(FATAL_ERROR "the first run's folder is not its own:\n${kept}\n${summary}")
endif()
# Ended: the folder is free again (and moves aside as before).
execute_process(COMMAND ${EXE} --nx 8 --ny 12 --velocity 2e-2 --quiet --threads 1 --out ${out} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT EXISTS ${out}.previous/summary.json)
  message(FATAL_ERROR "a rerun after the first run ended was refused (${rc})")
endif()
