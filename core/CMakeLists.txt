# One static library per module so that a module's dependencies are explicit
# (DESIGN.md "Module dependencies") and the linker enforces them.
function(sightline_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT srcs)
    # A module with no sources yet still gets its target so dependants link.
    set(srcs ${CMAKE_CURRENT_SOURCE_DIR}/src/empty_module.cpp)
  endif()
  add_library(sightline_${name} STATIC ${srcs})
  add_library(sightline::${name} ALIAS sightline_${name})
  target_include_directories(sightline_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(sightline_${name} PUBLIC ${M_DEPS} PRIVATE sightline_warnings)
  set_target_properties(sightline_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

sightline_module(common   DEPS nlohmann_json::nlohmann_json Threads::Threads opencv_core)
sightline_module(geometry DEPS sightline::common Eigen3::Eigen ${OpenCV_LIBS} yaml-cpp)
sightline_module(perception DEPS sightline::geometry)
# Camera calibration (issue 9): intrinsics from board views, the mount from a
# floor board, Clarke's direct lookup table. Only geometry below it.
sightline_module(calib    DEPS sightline::geometry)
sightline_module(mapping  DEPS sightline::geometry)
sightline_module(control  DEPS sightline::mapping)
sightline_module(robot    DEPS sightline::common PkgConfig::SERIALPORT)
target_include_directories(sightline_robot SYSTEM PUBLIC ${ASIO_INCLUDE_DIR})
target_compile_definitions(sightline_robot PUBLIC ASIO_STANDALONE)
sightline_module(sim      DEPS sightline::geometry sightline::robot)
include(src/sim/embed_scenarios.cmake)  # built-in scenario JSON compiled into sightline_sim
# The live pipeline must not depend on the simulator (issue 7): evaluation,
# the report and the scripted drive live in `eval`, which may use both.
sightline_module(pipeline DEPS sightline::perception sightline::mapping sightline::control
                               sightline::robot)
# The live session (frame source, worker, link, control loop, optional simulator)
# sits above pipeline because it builds the simulator; the GUI and `run` use it.
sightline_module(session  DEPS sightline::pipeline sightline::sim)
sightline_module(eval     DEPS sightline::pipeline sightline::sim sightline::session)
# The report's prose (resources/report/*.md.tpl) embedded at build time: no
# runtime path lookup. Re-configures when a template changes.
include(${CMAKE_CURRENT_SOURCE_DIR}/embed_report_templates.cmake)

add_library(sightline_core INTERFACE)
add_library(sightline::core ALIAS sightline_core)
target_link_libraries(sightline_core INTERFACE sightline::pipeline sightline::session sightline::eval sightline::calib)
