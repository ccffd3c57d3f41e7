# libFuzzer targets, one per decoder and one per file format (-DSIGHTLINE_BUILD_FUZZ=ON with clang):
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
#         -DSIGHTLINE_BUILD_FUZZ=ON -DSIGHTLINE_BUILD_GUI=OFF
#   ninja -C build-fuzz fuzz_arcos && build-fuzz/tests/fuzz/fuzz_arcos -max_total_time=60
# CTest runs each for a bounded time (label "fuzz").
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "SIGHTLINE_BUILD_FUZZ needs clang (libFuzzer); fuzz targets skipped")
  return()
endif()

# The codecs are compiled into each target with coverage instrumentation; they
# depend only on common (monotonicSeconds) and nlohmann-json.
set(codec_dir ${CMAKE_SOURCE_DIR}/core/src/robot)
set(codecs ${codec_dir}/arcos_codec.cpp ${codec_dir}/arcos_client.cpp ${codec_dir}/line_protocol.cpp
           ${codec_dir}/rosbridge.cpp ${codec_dir}/websocket_codec.cpp ${codec_dir}/robot_link.cpp)
set(SIGHTLINE_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz target runs under CTest")

# -fno-sanitize-recover: undefined behaviour stops the run like a crash (by
# default UBSan only prints, and libFuzzer would not count it).
set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

function(sightline_fuzz_target t)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(fuzz_${t} fuzz_${t}.cpp ${F_SOURCES})
  target_include_directories(fuzz_${t} PRIVATE ${CMAKE_SOURCE_DIR}/core/include ${CMAKE_SOURCE_DIR}/core/src)
  target_include_directories(fuzz_${t} SYSTEM PRIVATE ${ASIO_INCLUDE_DIR})
  target_compile_definitions(fuzz_${t} PRIVATE ASIO_STANDALONE)
  target_compile_options(fuzz_${t} PRIVATE ${fuzz_flags})
  target_link_options(fuzz_${t} PRIVATE ${fuzz_flags})
  target_link_libraries(fuzz_${t} PRIVATE ${F_LIBS})
  # New inputs go to the build tree; the committed seeds are only read.
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/fuzz_${t})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME fuzz.${t} COMMAND fuzz_${t} -max_total_time=${SIGHTLINE_FUZZ_SECONDS} -rss_limit_mb=1024 ${work}
                                  ${CMAKE_CURRENT_SOURCE_DIR}/corpus/fuzz_${t})
  set_tests_properties(fuzz.${t} PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

# Decoders (issue 3).
# The codecs are compiled once, instrumented, and linked into each decoder target
# (compiling them into every target cost five times the build time in CI).
add_library(fuzz_codecs OBJECT ${codecs})
target_include_directories(fuzz_codecs PRIVATE ${CMAKE_SOURCE_DIR}/core/include ${CMAKE_SOURCE_DIR}/core/src)
target_include_directories(fuzz_codecs SYSTEM PRIVATE ${ASIO_INCLUDE_DIR})
target_compile_definitions(fuzz_codecs PRIVATE ASIO_STANDALONE)
target_compile_options(fuzz_codecs PRIVATE ${fuzz_flags})
target_link_libraries(fuzz_codecs PRIVATE sightline::common nlohmann_json::nlohmann_json)
foreach(t arcos line rosbridge websocket uri)
  set(extra)
  if(t STREQUAL "uri")
    # link_uri.cpp also builds transports; fuzz only its parser through a small shim.
    set(extra ${codec_dir}/link_uri.cpp ${codec_dir}/asio_transports.cpp ${codec_dir}/serial_transport.cpp)
  endif()
  sightline_fuzz_target(${t} SOURCES $<TARGET_OBJECTS:fuzz_codecs> ${extra}
                        LIBS sightline::common nlohmann_json::nlohmann_json PkgConfig::SERIALPORT Threads::Threads)
endforeach()

# Files the program reads (issue 12). The loader's own source is compiled in
# with coverage and sanitizers (it wins over the same object in the module's
# static library); what it calls comes uninstrumented from the library.
set(src ${CMAKE_SOURCE_DIR}/core/src)
sightline_fuzz_target(camera_file SOURCES ${src}/geometry/camera_file.cpp LIBS sightline::geometry)
sightline_fuzz_target(preset SOURCES ${src}/common/params.cpp LIBS sightline::common)
sightline_fuzz_target(pose_file SOURCES ${src}/common/pose_file.cpp LIBS sightline::common)
sightline_fuzz_target(scenario SOURCES ${src}/sim/scenario_json.cpp LIBS sightline::sim)
sightline_fuzz_target(floor_model SOURCES ${src}/perception/colour_model.cpp LIBS sightline::perception)
sightline_fuzz_target(ground_lut SOURCES ${src}/geometry/ground_lut.cpp LIBS sightline::geometry)
# Not sightline::session: that pulls in the control module, which clang 14
# (the fuzz compiler) does not build; the reader needs only what is below
# (pose_file.cpp compiled in too, so that the index is fuzzed with coverage).
sightline_fuzz_target(recording_index SOURCES ${src}/session/replay_source.cpp ${src}/pipeline/frame_sources.cpp
                      ${src}/pipeline/network_source.cpp ${src}/common/pose_file.cpp
                      LIBS sightline::geometry ${OpenCV_LIBS})
