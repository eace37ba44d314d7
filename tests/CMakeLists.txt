add_subdirectory(unit)
add_subdirectory(dds)
add_subdirectory(integration)
add_subdirectory(bench)
add_subdirectory(install)
# The run loader of the plotting tools (deploy/tools/vantage_run.py), with Debian's python3.
add_test(NAME tools_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/vantage_run_test.py)
set_tests_properties(tools_test PROPERTIES LABELS unit TIMEOUT 120)
# README.md and docs/: links resolve inside the repository; the README's scenarios are the files.
add_test(NAME docs_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/docs_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_test PROPERTIES LABELS unit TIMEOUT 60)
