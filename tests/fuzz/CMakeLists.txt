# libFuzzer targets, one per decoder (-DSIGHTLINE_BUILD_FUZZ=ON with clang):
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

foreach(t arcos line rosbridge websocket uri)
  set(extra)
  if(t STREQUAL "uri")
    # link_uri.cpp also builds transports; fuzz only its parser through a small shim.
    set(extra ${codec_dir}/link_uri.cpp ${codec_dir}/asio_transports.cpp ${codec_dir}/serial_transport.cpp)
  endif()
  add_executable(fuzz_${t} fuzz_${t}.cpp ${codecs} ${extra})
  target_include_directories(fuzz_${t} PRIVATE ${CMAKE_SOURCE_DIR}/core/include)
  target_include_directories(fuzz_${t} SYSTEM PRIVATE ${ASIO_INCLUDE_DIR})
  target_compile_definitions(fuzz_${t} PRIVATE ASIO_STANDALONE)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${t} PRIVATE sightline::common nlohmann_json::nlohmann_json PkgConfig::SERIALPORT
                        Threads::Threads)
  add_test(NAME fuzz.${t} COMMAND fuzz_${t} -max_total_time=${SIGHTLINE_FUZZ_SECONDS} -rss_limit_mb=1024)
  set_tests_properties(fuzz.${t} PROPERTIES LABELS fuzz TIMEOUT 300)
endforeach()
