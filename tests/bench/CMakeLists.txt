add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE vantage::core benchmark::benchmark)
target_compile_options(core_bench PRIVATE ${VANTAGE_WARNINGS})
set_target_properties(core_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
# Smoke run so the benchmarks keep building and running; figures are read off a full run.
add_test(NAME core_bench_smoke COMMAND core_bench --benchmark_min_time=0.01)
set_tests_properties(core_bench_smoke PROPERTIES LABELS bench TIMEOUT 120)
