vantage_add_test(dds_test
  SOURCES dds_test.cpp rtps_guard_test.cpp
  DEPS vantage::dds
  LABELS dds
  TIMEOUT 120)
target_compile_definitions(dds_test PRIVATE VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
