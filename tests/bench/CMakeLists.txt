# Google Benchmark programs. Run them by hand (see docs/benchmarks.md); CTest runs each once,
# briefly, so they keep building and working.
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS *_bench.cc)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE intentsim::sim intentsim::predictor benchmark::benchmark)
  intentsim_set_flags(${name})
  add_test(NAME ${name}_smoke COMMAND ${name} --benchmark_min_time=0.01)
endforeach()
