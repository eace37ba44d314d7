vantage_add_executable(vantage-agent
  SOURCES main.cpp agent_node.cpp cao_agent.cpp realtime_agent.cpp realtime_cao_agent.cpp
  DEPS vantage::dds CLI11::CLI11)
