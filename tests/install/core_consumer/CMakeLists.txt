# A user's core-only project on an installed vantage (tests/install/install_test.sh builds it with
# every other dependency hidden: CMAKE_DISABLE_FIND_PACKAGE_fastrtps and the rest): COMPONENTS core
# needs Eigen alone.
cmake_minimum_required(VERSION 3.22)
project(vantage_core_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(VANTAGE_COMPONENTS core CACHE STRING "the components asked for (install_test.sh tries a bad one)")
find_package(vantage 0.1 REQUIRED COMPONENTS ${VANTAGE_COMPONENTS})
if(TARGET vantage::dds)
  message(FATAL_ERROR "COMPONENTS core brought vantage::dds in")
endif()
add_executable(core_consumer main.cpp)
target_link_libraries(core_consumer PRIVATE vantage::core)
