vantage_add_executable(vantage-simulator
  SOURCES main.cpp simulator_node.cpp cao_simulator.cpp realtime_simulator.cpp realtime_cao_simulator.cpp
  DEPS vantage::dds CLI11::CLI11)
