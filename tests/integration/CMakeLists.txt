vantage_add_test(launch_integration_test
  SOURCES launch_test.cpp
  DEPS vantage::dds nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 600)
target_compile_definitions(launch_integration_test PRIVATE
  VANTAGE_BIN_DIR="${PROJECT_BINARY_DIR}/bin" VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(launch_integration_test vantage-launch vantage-simulator vantage-coordinator vantage-agent)

# The hostile participant of the security tests.
vantage_add_executable(vantage-intruder SOURCES intruder.cpp DEPS vantage::dds nlohmann_json::nlohmann_json)
add_dependencies(launch_integration_test vantage-intruder)
