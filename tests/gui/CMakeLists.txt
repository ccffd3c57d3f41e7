# GUI tests (QtTest). Widgets without VTK run on the offscreen platform; the
# main window (VTK/OpenGL) runs under xvfb-run so no DISPLAY is needed.
find_package(Qt5 5.15 REQUIRED COMPONENTS Test Widgets)
find_program(XVFB_RUN xvfb-run)

function(sightline_gui_test name)
  add_executable(${name} ${name}.cpp)
  set_target_properties(${name} PROPERTIES AUTOMOC ON)
  target_link_libraries(${name} PRIVATE sightline::widgets Qt5::Test sightline_warnings)
  target_compile_definitions(${name} PRIVATE SIGHTLINE_TEST_DATA_DIR="${SIGHTLINE_TEST_DATA_DIR}"
                             SIGHTLINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endfunction()

# A test that needs a real X display (the main window's VTK/OpenGL pane): under
# xvfb-run when it exists, else on the offscreen platform.
function(sightline_xvfb_test test_name target)
  if(XVFB_RUN)
    add_test(NAME ${test_name} COMMAND ${XVFB_RUN} -a -s "-screen 0 1600x1000x24" $<TARGET_FILE:${target}>)
  else()
    add_test(NAME ${test_name} COMMAND ${target})
    set_tests_properties(${test_name} PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
  endif()
  set_tests_properties(${test_name} PROPERTIES LABELS gui TIMEOUT 180)
endfunction()

sightline_gui_test(test_gui_widgets)
add_test(NAME gui.widgets COMMAND test_gui_widgets)
set_tests_properties(gui.widgets PROPERTIES LABELS gui ENVIRONMENT "QT_QPA_PLATFORM=offscreen" TIMEOUT 120)

sightline_gui_test(test_gui_detector_registry)
add_test(NAME gui.detectorRegistry COMMAND test_gui_detector_registry)
set_tests_properties(gui.detectorRegistry PROPERTIES LABELS gui ENVIRONMENT "QT_QPA_PLATFORM=offscreen" TIMEOUT 120)

sightline_gui_test(test_gui_mainwindow)
if(XVFB_RUN)
  add_test(NAME gui.mainWindow COMMAND ${XVFB_RUN} -a -s "-screen 0 1600x1000x24" $<TARGET_FILE:test_gui_mainwindow>)
  # The real executable: --screenshot writes a PNG of the window and quits.
  add_test(NAME gui.screenshotCommand
           COMMAND ${CMAKE_COMMAND} -DXVFB_RUN=${XVFB_RUN} -DEXE=$<TARGET_FILE:sightline>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/screenshot-test.png -P ${CMAKE_CURRENT_SOURCE_DIR}/run_screenshot.cmake)
  set_tests_properties(gui.screenshotCommand PROPERTIES LABELS gui TIMEOUT 180)
  add_test(NAME gui.statsLog
           COMMAND ${CMAKE_COMMAND} -DXVFB_RUN=${XVFB_RUN} -DEXE=$<TARGET_FILE:sightline>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/stats-log-test.csv -P ${CMAKE_CURRENT_SOURCE_DIR}/run_stats_log.cmake)
  set_tests_properties(gui.statsLog PROPERTIES LABELS gui TIMEOUT 180)
  # The binary under test must not read or write the settings file of whoever runs the tests.
  set_tests_properties(gui.screenshotCommand gui.statsLog PROPERTIES ENVIRONMENT "SIGHTLINE_NO_SETTINGS=1")
else()
  add_test(NAME gui.mainWindow COMMAND test_gui_mainwindow)
  set_tests_properties(gui.mainWindow PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
endif()
set_tests_properties(gui.mainWindow PROPERTIES LABELS gui TIMEOUT 180)

# Record toggle, replay timeline, errors in the banner (issue 11).
sightline_gui_test(test_gui_record_replay)
sightline_xvfb_test(gui.recordReplay test_gui_record_replay)

# Gamepad driving through an SDL virtual controller (issue 11): needs the main window, so Xvfb.
sightline_gui_test(test_gui_gamepad)
find_package(SDL2 REQUIRED CONFIG)  # the test plugs in SDL virtual controllers itself
target_link_libraries(test_gui_gamepad PRIVATE SDL2::SDL2)
sightline_xvfb_test(gui.gamepad test_gui_gamepad)

# Plots over time and the report figure (issue 11); the report grabs the VTK pane, so Xvfb.
sightline_gui_test(test_gui_report)
sightline_xvfb_test(gui.report test_gui_report)

# Calibration wizard on synthetic chessboard renders (issue 9); reuses the calib unit tests' renderer.
sightline_gui_test(test_gui_calibration_wizard)
target_sources(test_gui_calibration_wizard PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/calib/board_render.cpp)
target_include_directories(test_gui_calibration_wizard PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/calib)
sightline_xvfb_test(gui.calibrationWizard test_gui_calibration_wizard)

# The lab bench (issue 11): settings file, File → Open recording…, A/B view, network cameras, camera controls.
sightline_gui_test(test_gui_lab_bench)
sightline_xvfb_test(gui.labBench test_gui_lab_bench)
