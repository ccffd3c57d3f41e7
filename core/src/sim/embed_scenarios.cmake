# Built-in scenarios: resources/scenarios/builtin/*.json compiled into the sim
# library as raw strings (no runtime file lookup). Included from core/CMakeLists.txt
# after the sim module is declared. The generated file is rebuilt whenever a
# scenario file changes (and a new file is picked up at the next configure).
set(SIGHTLINE_SCENARIO_DIR ${PROJECT_SOURCE_DIR}/resources/scenarios/builtin)
file(GLOB SIGHTLINE_BUILTIN_SCENARIOS CONFIGURE_DEPENDS ${SIGHTLINE_SCENARIO_DIR}/*.json)
list(SORT SIGHTLINE_BUILTIN_SCENARIOS)
set(SIGHTLINE_SCENARIO_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_scenarios_data.cpp)
add_custom_command(
  OUTPUT ${SIGHTLINE_SCENARIO_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SIGHTLINE_SCENARIO_CPP} -DDIR=${SIGHTLINE_SCENARIO_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/embed_scenarios_gen.cmake
  DEPENDS ${SIGHTLINE_BUILTIN_SCENARIOS} ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/embed_scenarios_gen.cmake
  COMMENT "Embedding built-in scenarios"
  VERBATIM)
target_sources(sightline_sim PRIVATE ${SIGHTLINE_SCENARIO_CPP})
