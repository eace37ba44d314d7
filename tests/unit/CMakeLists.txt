vantage_add_test(core_unit_test
  SOURCES
    safety_filter_test.cpp
    geometry_test.cpp
    virtual_field_test.cpp
    importance_test.cpp
    coverage_test.cpp
    small_qp_test.cpp
    controller_test.cpp
    exact_field_test.cpp
    cao_test.cpp
    segment_test.cpp
    checkpoint_test.cpp
    realtime_core_test.cpp
    camera_test.cpp
    surface_score_test.cpp
    survey_test.cpp
    reconstructability_test.cpp
  DEPS vantage::core
  LABELS unit)

vantage_add_test(support_unit_test
  SOURCES
    scenario_test.cpp
    inprocess_test.cpp
    modes_test.cpp
    cao_mission_test.cpp
    terrain_io_test.cpp
    wal_test.cpp
    process_test.cpp
    realtime_test.cpp
    image_set_test.cpp
    boot_barrier_test.cpp
  DEPS vantage::support
  LABELS unit)
target_compile_definitions(support_unit_test PRIVATE VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The core stays pure: no middleware, logging, YAML or generated-message headers (STYLE.md).
add_test(NAME core_has_no_middleware_includes
  COMMAND sh -c "! grep -rnE '#include [<\"](fastdds|fastrtps|fastcdr|spdlog|yaml-cpp|nlohmann|CLI|vantage\\.h|vantagePubSubTypes)' '${PROJECT_SOURCE_DIR}/common/core'")
set_tests_properties(core_has_no_middleware_includes PROPERTIES LABELS unit)

# vantage-view's server, model and .npy reader (deploy/viewer), on loopback sockets.
vantage_add_test(viewer_unit_test
  SOURCES viewer_test.cpp
  DEPS vantage::viewer
  LABELS unit)
target_compile_definitions(viewer_unit_test PRIVATE VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
