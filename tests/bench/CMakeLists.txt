find_package(benchmark REQUIRED)
# One benchmark program per file: tests/bench/bench_<name>.cpp
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${benches})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sightline::core benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE SIGHTLINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # A short smoke run in CTest so benchmarks keep compiling and running; the
  # figures come from running the program itself.
  add_test(NAME bench.${name} COMMAND ${name} --benchmark_min_time=0.01)
  set_tests_properties(bench.${name} PROPERTIES LABELS bench)
endforeach()
