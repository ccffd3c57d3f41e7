# Runs `sightline --screenshot OUT` (with the report figure and the Plots pane
# from the same frame) under xvfb-run and checks that non-empty PNGs were written.
file(REMOVE ${OUT} ${OUT}.report.png ${OUT}.report.pdf ${OUT}.plots.png)
execute_process(COMMAND ${XVFB_RUN} -a -s "-screen 0 1600x1000x24" ${EXE} --screenshot ${OUT} --screenshot-frames 10
                        --screenshot-report ${OUT}.report.png --screenshot-plots ${OUT}.plots.png
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 150)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "sightline --screenshot failed (${rc}): ${out} ${err}")
endif()
foreach(png ${OUT} ${OUT}.report.png ${OUT}.plots.png)
  if(NOT EXISTS ${png})
    message(FATAL_ERROR "no image written to ${png}")
  endif()
  file(SIZE ${png} size)
  file(READ ${png} magic LIMIT 8 HEX)
  if(size LESS 10000 OR NOT magic STREQUAL "89504e470d0a1a0a")
    message(FATAL_ERROR "${png} is not a plausible PNG (${size} bytes, magic ${magic})")
  endif()
endforeach()
if(NOT EXISTS ${OUT}.report.pdf)
  message(FATAL_ERROR "the report figure's PDF was not written beside it")
endif()
# An extra figure without --screenshot is a usage error, not ignored.
execute_process(COMMAND ${EXE} --screenshot-plots ${OUT}.x.png RESULT_VARIABLE rc1 ERROR_VARIABLE err1 TIMEOUT 30)
if(rc1 EQUAL 0 OR NOT err1 MATCHES "needs --screenshot")
  message(FATAL_ERROR "--screenshot-plots alone should fail with a message (rc ${rc1}): ${err1}")
endif()
# A bad option must fail with a message, not crash.
# SIGHTLINE_NO_DIALOGS: start-up errors go to stderr only (no dialog waiting for a click).
execute_process(COMMAND ${CMAKE_COMMAND} -E env SIGHTLINE_NO_DIALOGS=1 ${XVFB_RUN} -a ${EXE} --scenario no-such-scenario --quit-after-s 5
                RESULT_VARIABLE rc2 ERROR_VARIABLE err2 TIMEOUT 60)
if(rc2 EQUAL 0 OR NOT err2 MATCHES "no-such-scenario")
  message(FATAL_ERROR "a bad --scenario should fail naming it (rc ${rc2}): ${err2}")
endif()
# An unreadable floor model is refused with its name, not ignored.
file(WRITE ${OUT}.bad-model.yml "not a floor model\n")
execute_process(COMMAND ${CMAKE_COMMAND} -E env SIGHTLINE_NO_DIALOGS=1 ${XVFB_RUN} -a ${EXE} --floor-model ${OUT}.bad-model.yml --quit-after-s 5
                RESULT_VARIABLE rc3 ERROR_VARIABLE err3 TIMEOUT 60)
if(rc3 EQUAL 0 OR NOT err3 MATCHES "floor model")
  message(FATAL_ERROR "a bad --floor-model should fail naming it (rc ${rc3}): ${err3}")
endif()
