vantage_add_executable(vantage-launch
  SOURCES launcher/main.cpp launcher/launcher.cpp
  DEPS vantage::dds CLI11::CLI11)
target_compile_definitions(vantage-launch PRIVATE VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(vantage-launch PRIVATE ${PROJECT_SOURCE_DIR})

# vantage-reconstruct: a run's image set through COLMAP, scored against the truth.
vantage_add_executable(vantage-reconstruct
  SOURCES reconstruct/main.cpp reconstruct/reconstruct.cpp
  DEPS vantage::support CLI11::CLI11 SQLite::SQLite3 nlohmann_json::nlohmann_json)
target_include_directories(vantage-reconstruct PRIVATE ${PROJECT_SOURCE_DIR})

# vantage-view: the web viewer. Its page is built in (no file to find at run time).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/viewer/page.html VANTAGE_PAGE_HTML)
set(VANTAGE_PAGE_CPP ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cpp)
file(WRITE ${VANTAGE_PAGE_CPP}.in "namespace vantage::view {\nextern const char* const kPageHtml;\nconst char* const kPageHtml = R\"vantagepage(@VANTAGE_PAGE_HTML@)vantagepage\";\n}\n")
configure_file(${VANTAGE_PAGE_CPP}.in ${VANTAGE_PAGE_CPP} @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/page.html)
vantage_add_library(viewer
  SOURCES viewer/http_server.cpp viewer/view_model.cpp
  DEPS vantage::support vantage::dds nlohmann_json::nlohmann_json)
vantage_add_executable(vantage-view
  SOURCES viewer/main.cpp ${VANTAGE_PAGE_CPP}
  DEPS vantage::viewer CLI11::CLI11)
