vantage_add_executable(vantage-coordinator
  SOURCES main.cpp coordinator_node.cpp fold_log.cpp cao_coordinator.cpp realtime_coordinator.cpp
  DEPS vantage::dds CLI11::CLI11)
