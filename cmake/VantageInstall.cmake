# cmake --install: the executables, the scenarios, the plot tools, and a CMake package for a
# user's own code.
#
#   find_package(vantage 0.1 REQUIRED COMPONENTS core)    # the maths: Eigen only
#   target_link_libraries(my_tool PRIVATE vantage::core)
#   find_package(vantage 0.1 REQUIRED)                    # every component: core support msgs dds
#   target_link_libraries(my_node PRIVATE vantage::dds)    # + scenarios, run records, Fast DDS glue
#
# The headers keep their paths under include/vantage (#include "common/core/geometry.hpp"), as in
# this tree; the topic types fastddsgen generates (vantage.h, vantagePubSubTypes.h) go beside
# them. The version comes from project(VERSION) alone.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(VANTAGE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/vantage)
set(VANTAGE_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/vantage)

# Two export sets, so that a core-only user (COMPONENTS core) needs Eigen alone: vantageCore
# (vantage::core) and vantageTargets (support, msgs, dds: Fast DDS, GDAL, yaml-cpp, spdlog, ...).
install(TARGETS vantage_core
        EXPORT vantageCoreTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${VANTAGE_INSTALL_INCLUDEDIR})
install(TARGETS vantage_support vantage_msgs vantage_dds
        EXPORT vantageTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${VANTAGE_INSTALL_INCLUDEDIR})
install(TARGETS vantage-launch vantage-simulator vantage-coordinator vantage-agent vantage-view
                vantage-reconstruct
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The plot and table tools, which the installed vantage-launch runs from here (bin/../share).
file(GLOB VANTAGE_TOOLS ${PROJECT_SOURCE_DIR}/deploy/tools/*.py)
install(PROGRAMS ${VANTAGE_TOOLS} DESTINATION ${CMAKE_INSTALL_DATADIR}/vantage/tools)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/common/core ${PROJECT_SOURCE_DIR}/common/dds
        DESTINATION ${VANTAGE_INSTALL_INCLUDEDIR}/common FILES_MATCHING PATTERN "*.hpp")
# The support layer's headers; cli.hpp is the executables' (CLI11), not the package's.
file(GLOB VANTAGE_SUPPORT_HEADERS ${PROJECT_SOURCE_DIR}/common/*.hpp)
list(FILTER VANTAGE_SUPPORT_HEADERS EXCLUDE REGEX "/cli\\.hpp$")
install(FILES ${VANTAGE_SUPPORT_HEADERS} DESTINATION ${VANTAGE_INSTALL_INCLUDEDIR}/common)
install(FILES ${PROJECT_BINARY_DIR}/idl/generated/vantage.h ${PROJECT_BINARY_DIR}/idl/generated/vantagePubSubTypes.h
        DESTINATION ${VANTAGE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/scenarios DESTINATION ${CMAKE_INSTALL_DATADIR}/vantage)

install(EXPORT vantageCoreTargets NAMESPACE vantage:: DESTINATION ${VANTAGE_INSTALL_CMAKEDIR})
install(EXPORT vantageTargets NAMESPACE vantage:: DESTINATION ${VANTAGE_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/vantageConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/vantageConfig.cmake
                              INSTALL_DESTINATION ${VANTAGE_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vantageConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vantageConfig.cmake ${PROJECT_BINARY_DIR}/vantageConfigVersion.cmake
        DESTINATION ${VANTAGE_INSTALL_CMAKEDIR})
