# Topic types: fastddsgen runs at build time; nothing generated is committed.
set(IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${IDL_OUT})
set(IDL_GENERATED
  ${IDL_OUT}/vantage.h
  ${IDL_OUT}/vantage.cxx
  ${IDL_OUT}/vantagePubSubTypes.h
  ${IDL_OUT}/vantagePubSubTypes.cxx)
add_custom_command(
  OUTPUT ${IDL_GENERATED}
  # -replace: without it fastddsgen silently keeps stale files (FASTDDS-NOTES.md).
  COMMAND ${FASTDDSGEN} -replace -d ${IDL_OUT} ${CMAKE_CURRENT_SOURCE_DIR}/vantage.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vantage.idl
  COMMENT "fastddsgen vantage.idl"
  VERBATIM)
add_library(vantage_msgs STATIC ${IDL_GENERATED})
add_library(vantage::msgs ALIAS vantage_msgs)
# Generated code gets no warning flags; consumers see it as a system include.
set_target_properties(vantage_msgs PROPERTIES EXPORT_NAME msgs)
target_include_directories(vantage_msgs SYSTEM PUBLIC $<BUILD_INTERFACE:${IDL_OUT}> $<INSTALL_INTERFACE:include/vantage>)
target_link_libraries(vantage_msgs PUBLIC fastcdr fastrtps)
