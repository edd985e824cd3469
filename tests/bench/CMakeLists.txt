# Google Benchmark programs. Run them by hand (see docs/benchmarks.md); CTest runs each once,
# briefly, so they keep building and working.
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS *_bench.cc)
if(NOT INTENTSIM_BUILD_RENDER)
  list(FILTER bench_sources EXCLUDE REGEX "render_bench\\.cc$")
endif()
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE intentsim::sim intentsim::predictor benchmark::benchmark)
  intentsim_set_flags(${name})
  add_test(NAME ${name}_smoke COMMAND ${name} --benchmark_min_time=0.01)
endforeach()
if(TARGET render_bench)
  target_link_libraries(render_bench PRIVATE intentsim::render)
endif()
# Scenes made by the benchmarks (tests/common/many_goals_scene.h).
target_include_directories(world_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
