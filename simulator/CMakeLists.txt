vantage_add_executable(vantage-simulator
  SOURCES main.cpp simulator_node.cpp
  DEPS vantage::dds CLI11::CLI11)
