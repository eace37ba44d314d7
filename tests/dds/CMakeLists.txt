vantage_add_test(dds_test
  SOURCES dds_test.cpp
  DEPS vantage::dds
  LABELS dds
  TIMEOUT 120)
