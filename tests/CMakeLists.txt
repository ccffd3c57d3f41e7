find_package(GTest REQUIRED)
include(GoogleTest)

set(SIGHTLINE_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(SIGHTLINE_REAL_DATA_DIR ${CMAKE_SOURCE_DIR}/../shared/data/real CACHE PATH
    "real RGB-D frames (PROVENANCE.md, rgbd-frames/); tests that need them skip when absent")

# One test program per core module: tests/unit/<module>/*.cpp
function(sightline_unit_tests module)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${module}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(test_${module} ${srcs})
  # perception and sim still hold same-named helpers in several files.
  if(NOT module MATCHES "^(perception|sim)$")
    sightline_unity(test_${module})
  endif()
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit)
  target_link_libraries(test_${module} PRIVATE sightline::${module} ${ARGN} GTest::gtest GTest::gtest_main
                        sightline_warnings)
  target_compile_definitions(test_${module} PRIVATE
    SIGHTLINE_TEST_DATA_DIR="${SIGHTLINE_TEST_DATA_DIR}"
    SIGHTLINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SIGHTLINE_REAL_DATA_DIR="${SIGHTLINE_REAL_DATA_DIR}")
  gtest_discover_tests(test_${module} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endfunction()

foreach(m common geometry perception mapping control robot sim pipeline eval session calib)
  sightline_unit_tests(${m})
endforeach()
# The seed 004 perception tests render moving sequences with the simulator.
if(TARGET test_perception)
  target_link_libraries(test_perception PRIVATE sightline::sim)
endif()
# The closed-loop pipeline tests drive the simulated robot (tests only: the
# pipeline module itself does not link the simulator).
# The calibration tests use OpenCV's sample chessboard views when Debian's
# opencv-doc is installed (they skip otherwise).
if(TARGET test_calib)
  set(SIGHTLINE_OPENCV_SAMPLES_DIR /usr/share/doc/opencv-doc/examples/data CACHE PATH
      "OpenCV sample data (left01..14.jpg); calibration tests skip when absent")
  target_compile_definitions(test_calib PRIVATE SIGHTLINE_OPENCV_SAMPLES_DIR="${SIGHTLINE_OPENCV_SAMPLES_DIR}")
endif()
if(TARGET test_pipeline)
  target_link_libraries(test_pipeline PRIVATE sightline::sim)
endif()

# core must not include Qt (DESIGN.md): a test that fails on any Qt include.
add_test(NAME core.noQtIncludes
         COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_SOURCE_DIR}/core -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_qt.cmake)
set_tests_properties(core.noQtIncludes PROPERTIES LABELS unit)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/CMakeLists.txt)
  add_subdirectory(e2e)
endif()
if(SIGHTLINE_BUILD_GUI AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gui/CMakeLists.txt)
  add_subdirectory(gui)
endif()
if(SIGHTLINE_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(SIGHTLINE_BUILD_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
