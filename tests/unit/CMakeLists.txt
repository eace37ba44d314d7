vantage_add_test(core_unit_test
  SOURCES
    geometry_test.cpp
    virtual_field_test.cpp
    importance_test.cpp
    coverage_test.cpp
    small_qp_test.cpp
    controller_test.cpp
  DEPS vantage::core
  LABELS unit)
