vantage_add_executable(vantage-launch
  SOURCES launcher/main.cpp launcher/launcher.cpp
  DEPS vantage::dds CLI11::CLI11)
target_compile_definitions(vantage-launch PRIVATE VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(vantage-launch PRIVATE ${PROJECT_SOURCE_DIR})
