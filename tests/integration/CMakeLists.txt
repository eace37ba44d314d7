# 340 s on a quiet day (the real-time cases took it from 300 s); this machine's shared vCPUs
# run up to 1.8× slower at times, hence the room.
vantage_add_test(launch_integration_test
  SOURCES launch_test.cpp
  DEPS vantage::dds nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 900)
target_compile_definitions(launch_integration_test PRIVATE
  VANTAGE_BIN_DIR="${PROJECT_BINARY_DIR}/bin" VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(launch_integration_test vantage-launch vantage-simulator vantage-coordinator vantage-agent)

# The hostile participant of the security tests.
vantage_add_executable(vantage-intruder SOURCES intruder.cpp DEPS vantage::dds nlohmann_json::nlohmann_json)
add_dependencies(launch_integration_test vantage-intruder)

# A stand-in for vantage-simulator in real time written only from docs/realtime.md's contract:
# plain Fast DDS, the IDL's types and yaml-cpp, none of vantage's code.
vantage_add_executable(vantage-standin SOURCES standin_simulator.cpp DEPS vantage::msgs yaml-cpp)
add_dependencies(launch_integration_test vantage-standin)

# A short randomised fault campaign (deploy/tools/fault_campaign.py): eight seeded schedules
# (seeds 5-12: kills of the simulator, the coordinator and agents, an agent restart, a pause,
# 2 and 5 % loss, a second mission on the domain, an outsider rogue, an RTPS forger, both
# missions), every invariant checked. The docs/faults.md gives the command for a long one.
add_test(NAME fault_campaign_short
  COMMAND python3 ${PROJECT_SOURCE_DIR}/deploy/tools/fault_campaign.py --seeds 8 --first 5
          --out ${PROJECT_BINARY_DIR}/fault_campaign --domain 225)
set_tests_properties(fault_campaign_short PROPERTIES LABELS integration TIMEOUT 900)
# The same in real time (--real-time, rate 5): seeds 3-5, a cao mission with three agents killed
# (one restarted) beside an outsider rogue, a lossy cao mission, and an angle-aware one whose
# coordinator is killed beside a second mission on the domain and an RTPS forger, over a lossy
# link.
add_test(NAME fault_campaign_short_realtime
  COMMAND python3 ${PROJECT_SOURCE_DIR}/deploy/tools/fault_campaign.py --real-time --seeds 3 --first 3
          --out ${PROJECT_BINARY_DIR}/fault_campaign_realtime --domain 224)
set_tests_properties(fault_campaign_short_realtime PROPERTIES LABELS integration TIMEOUT 600)

# vantage-view in headless Chromium (Debian's chromium, DevTools over a pipe): a replay, a live
# mission with an agent killed, the terrain mission; screenshots go to build/viewer_artefacts.
# Domains 229 and 230; skipped (77) without chromium.
add_test(NAME viewer_browser_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.py ${PROJECT_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
          ${PROJECT_BINARY_DIR}/viewer_artefacts 229)
set_tests_properties(viewer_browser_test PROPERTIES LABELS integration TIMEOUT 600 SKIP_RETURN_CODE 77)
