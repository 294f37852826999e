if(SLITHERS_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(core_bench core/core_bench.cpp)
  target_link_libraries(core_bench PRIVATE slithers::core benchmark::benchmark)
  slithers_enable_warnings(core_bench)

  # Per-step time / iteration distributions of the paper runs and of random robots.
  add_executable(step_stats core/step_stats.cpp)
  target_link_libraries(step_stats PRIVATE slithers::core slithers_test_support)
  slithers_enable_warnings(step_stats)
endif()
