# End-to-end tests: shell scripts that drive sightline-cli (tests/e2e/*.sh), and
# GoogleTest programs (tests/e2e/*.cpp) that run the CLI or the simulator loop.
file(GLOB scripts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.sh)
foreach(s ${scripts})
  get_filename_component(name ${s} NAME_WE)
  add_test(NAME e2e.${name} COMMAND bash ${s})
  set_tests_properties(e2e.${name} PROPERTIES LABELS e2e TIMEOUT 600
    ENVIRONMENT "CLI=$<TARGET_FILE:sightline-cli>;SOURCE_DIR=${CMAKE_SOURCE_DIR};WORK=${CMAKE_CURRENT_BINARY_DIR}/${name};SIGHTLINE_NO_SETTINGS=1")
endforeach()

file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(srcs)
  add_executable(test_e2e ${srcs})
  target_link_libraries(test_e2e PRIVATE sightline::core GTest::gtest GTest::gtest_main sightline_warnings)
  target_compile_definitions(test_e2e PRIVATE SIGHTLINE_CLI="$<TARGET_FILE:sightline-cli>"
                             SIGHTLINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(test_e2e sightline-cli)
  gtest_discover_tests(test_e2e PROPERTIES LABELS e2e DISCOVERY_TIMEOUT 60)
endif()

# Serial link faults over ptys (issue 12): a program of its own, because it
# interposes ioctl (for libserialport's modem-line calls on a pty) and moves
# into a private mount namespace.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/serial/serial_faults.cpp)
  add_executable(test_serial_faults serial/serial_faults.cpp)
  target_link_libraries(test_serial_faults PRIVATE sightline::core GTest::gtest GTest::gtest_main
                        sightline_warnings ${CMAKE_DL_LIBS} util)
  target_link_options(test_serial_faults PRIVATE -Wl,--export-dynamic-symbol=ioctl)
  gtest_discover_tests(test_serial_faults PROPERTIES LABELS e2e DISCOVERY_TIMEOUT 60)
endif()
