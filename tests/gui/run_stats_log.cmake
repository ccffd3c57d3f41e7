# `sightline --stats-log FILE` (soak runs): a header and a line every 10 s with
# frames per second, the median pipeline time and resident memory; an
# unwritable path is refused at start-up naming the option.
file(REMOVE ${OUT})
execute_process(COMMAND ${CMAKE_COMMAND} -E env SIGHTLINE_NO_DIALOGS=1 ${XVFB_RUN} -a -s "-screen 0 1600x1000x24"
                        ${EXE} --mode autonomous --quit-after-s 14 --stats-log ${OUT}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "sightline --stats-log failed (${rc}): ${out} ${err}")
endif()
file(STRINGS ${OUT} lines)
list(LENGTH lines n)
if(n LESS 2)
  message(FATAL_ERROR "stats log ${OUT} has ${n} lines, expected a header and at least one row")
endif()
list(GET lines 0 header)
if(NOT header STREQUAL "t_s,fps,total_ms_median,rss_mb,collisions,sim_s,colour_ms_median,edge_ms_median,fusion_ms_median,contacts_ms_median,map_ms_median,control_ms_median")
  message(FATAL_ERROR "stats log header is '${header}'")
endif()
list(GET lines 1 row)
string(REPLACE "," ";" f "${row}")
list(GET f 1 fps)
list(GET f 2 total)
list(GET f 3 rss)
list(GET f 6 colour)
list(GET f 11 control)
if(NOT fps GREATER 1 OR NOT total GREATER 0 OR NOT rss GREATER 50 OR NOT colour GREATER 0 OR NOT control GREATER 0
   OR colour GREATER total)
  message(FATAL_ERROR "implausible stats row '${row}' (fps ${fps}, total ms ${total}, rss MB ${rss})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env SIGHTLINE_NO_DIALOGS=1 ${XVFB_RUN} -a ${EXE}
                        --stats-log ${OUT}.missing-dir/stats.csv --quit-after-s 5
                RESULT_VARIABLE rc2 ERROR_VARIABLE err2 TIMEOUT 60)
if(rc2 EQUAL 0 OR NOT err2 MATCHES "--stats-log")
  message(FATAL_ERROR "an unwritable --stats-log should fail naming it (rc ${rc2}): ${err2}")
endif()
