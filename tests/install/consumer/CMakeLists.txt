# A user's own project on an installed vantage (tests/install/install_test.sh builds it against
# a prefix): find_package(vantage) and the exported targets, nothing from vantage's tree.
cmake_minimum_required(VERSION 3.22)
project(vantage_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(vantage 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vantage::dds)
