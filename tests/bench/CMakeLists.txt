add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE vantage::core benchmark::benchmark)
target_compile_options(core_bench PRIVATE ${VANTAGE_WARNINGS})
set_target_properties(core_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
# Smoke run so the benchmarks keep building and running; figures are read off a full run.
add_test(NAME core_bench_smoke COMMAND core_bench --benchmark_min_time=0.01)
set_tests_properties(core_bench_smoke PROPERTIES LABELS bench TIMEOUT 120)

add_executable(lockstep_bench lockstep_bench.cpp)
target_link_libraries(lockstep_bench PRIVATE benchmark::benchmark nlohmann_json::nlohmann_json vantage::dds)
target_compile_options(lockstep_bench PRIVATE ${VANTAGE_WARNINGS})
target_compile_definitions(lockstep_bench PRIVATE
  VANTAGE_BIN_DIR="${PROJECT_BINARY_DIR}/bin" VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(lockstep_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
add_dependencies(lockstep_bench vantage-launch vantage-simulator vantage-coordinator vantage-agent)

add_executable(cao_bench cao_bench.cpp)
target_link_libraries(cao_bench PRIVATE vantage::core benchmark::benchmark GDAL::GDAL)
target_compile_options(cao_bench PRIVATE ${VANTAGE_WARNINGS})
set_target_properties(cao_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
add_test(NAME cao_bench_smoke COMMAND cao_bench --benchmark_min_time=0.01 "--benchmark_filter=/4$|BM_Visibility/4/|GdalViewshed/100/")
set_tests_properties(cao_bench_smoke PROPERTIES LABELS bench TIMEOUT 120)

# One forged GAP's cost to its receiver (docs/faults.md, Still open): not in the smoke runs (it sleeps on
# discovery and takes seconds by design).
add_executable(gap_cost_bench gap_cost_bench.cpp)
target_link_libraries(gap_cost_bench PRIVATE vantage::dds benchmark::benchmark)
target_compile_options(gap_cost_bench PRIVATE ${VANTAGE_WARNINGS})
set_target_properties(gap_cost_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

# The write-ahead log's checksum (CRC-32, and the FNV-1a of format 1 beside it) and one Append.
add_executable(wal_bench wal_bench.cpp)
target_link_libraries(wal_bench PRIVATE vantage::support benchmark::benchmark)
target_compile_options(wal_bench PRIVATE ${VANTAGE_WARNINGS})
set_target_properties(wal_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
add_test(NAME wal_bench_smoke COMMAND wal_bench --benchmark_min_time=0.01)
set_tests_properties(wal_bench_smoke PROPERTIES LABELS bench TIMEOUT 120)
