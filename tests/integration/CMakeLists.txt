# The mission as processes: one test binary, run as five CTest entries by theme, so that a
# failure's entry says what broke and ctest -j runs them side by side (each process holds a block
# of domains of its own: tests/test_domains.hpp). The filters partition the binary's cases: a
# case added that no theme names runs in launch_runs. 340 s in all on a quiet day; this machine's
# shared vCPUs run up to 1.8x slower at times, hence the room.
add_executable(launch_integration_test launch_test.cpp)
target_compile_options(launch_integration_test PRIVATE ${VANTAGE_WARNINGS})
target_link_libraries(launch_integration_test PRIVATE vantage::dds nlohmann_json::nlohmann_json
                      GTest::gtest GTest::gtest_main)
set_target_properties(launch_integration_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
set(VANTAGE_LAUNCH_SECURITY "Launch.Hostile*:Launch.*Rogue*:Launch.AForged*:Launch.*Forger*:Launch.*Flood*:Launch.UnderRtps*:Launch.Secure*:Launch.ARevoked*:Launch.APki*:Launch.AnInsiders*:Launch.TwoMissions*:Launch.ASecondAgent*:Launch.ASecondLauncher*")
set(VANTAGE_LAUNCH_FAULTS "Launch.*Kill*:Launch.*Restart*:Launch.*Resume*:Launch.*Paused*:Launch.*Crash*:Launch.LostSamples*:Launch.AHung*:Launch.ADamaged*:Launch.AFullDisk*:Launch.*Dies*:Launch.*LogTail*:Launch.CaoMissionGoesOn*:Launch.CaoMissionTakes*:Launch.CaoMissionStarts*:Launch.TheSimulatorKilled*:Launch.AnAgentPaused*:Launch.FaultInjection*")
add_test(NAME launch_runs COMMAND launch_integration_test "--gtest_filter=Launch.*-${VANTAGE_LAUNCH_SECURITY}:${VANTAGE_LAUNCH_FAULTS}")
set_tests_properties(launch_runs PROPERTIES LABELS integration TIMEOUT 300)
add_test(NAME launch_security COMMAND launch_integration_test "--gtest_filter=${VANTAGE_LAUNCH_SECURITY}")
set_tests_properties(launch_security PROPERTIES LABELS integration TIMEOUT 450)
add_test(NAME launch_faults COMMAND launch_integration_test "--gtest_filter=${VANTAGE_LAUNCH_FAULTS}")
set_tests_properties(launch_faults PROPERTIES LABELS integration TIMEOUT 700)
add_test(NAME launch_multihost COMMAND launch_integration_test --gtest_filter=Multihost.*)
set_tests_properties(launch_multihost PROPERTIES LABELS integration TIMEOUT 300)
add_test(NAME launch_realtime COMMAND launch_integration_test --gtest_filter=RealTime.*)
set_tests_properties(launch_realtime PROPERTIES LABELS integration TIMEOUT 450)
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
          --out ${PROJECT_BINARY_DIR}/fault_campaign --domain auto)
set_tests_properties(fault_campaign_short PROPERTIES LABELS integration TIMEOUT 900)
# The same in real time (--real-time, rate 5): seeds 3-5, a cao mission with three agents killed
# (one restarted) beside an outsider rogue, a lossy cao mission, and an angle-aware one whose
# coordinator is killed beside a second mission on the domain and an RTPS forger, over a lossy
# link.
add_test(NAME fault_campaign_short_realtime
  COMMAND python3 ${PROJECT_SOURCE_DIR}/deploy/tools/fault_campaign.py --real-time --seeds 3 --first 3
          --out ${PROJECT_BINARY_DIR}/fault_campaign_realtime --domain auto)
set_tests_properties(fault_campaign_short_realtime PROPERTIES LABELS integration TIMEOUT 600)

# vantage-view in headless Chromium (Debian's chromium, DevTools over a pipe): a replay, a live
# mission with an agent killed, the terrain mission; screenshots go to build/viewer_artefacts.
# Two domains of a block no other test holds (vantage_python.reserved_domains); skipped (77)
# without chromium.
add_test(NAME viewer_browser_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.py ${PROJECT_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
          ${PROJECT_BINARY_DIR}/viewer_artefacts auto)
set_tests_properties(viewer_browser_test PROPERTIES LABELS integration TIMEOUT 600 SKIP_RETURN_CODE 77)
