add_subdirectory(unit)
add_subdirectory(dds)
add_subdirectory(integration)
add_subdirectory(bench)
add_subdirectory(install)
# The run loader of the plotting tools (deploy/tools/vantage_run.py), with Debian's python3.
add_test(NAME tools_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/vantage_run_test.py)
set_tests_properties(tools_test PROPERTIES LABELS unit TIMEOUT 120)
# Every C++ file is laid out as .clang-format says (clang-format 14).
add_test(NAME format_check COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/format_check.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(format_check PROPERTIES LABELS unit TIMEOUT 120)
# README.md and docs/: links resolve inside the repository; the README's scenarios are the files.
add_test(NAME docs_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/docs_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_test PROPERTIES LABELS unit TIMEOUT 60)
# Every command README.md and docs/ show is run by a test: this one runs the tools, the paper
# run, the comparison, the tables and the benches at small sizes, with the PATH it is given (a
# python3 there that is not Debian's is what a user's tools meet), and checks that every other
# shown program has a CTest test that runs it. Domains 190 and 191.
add_test(NAME docs_commands_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/commands_test.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} auto)
set_tests_properties(docs_commands_test PROPERTIES LABELS integration TIMEOUT 900)
# vantage-reconstruct on a small scene (a short paper run with cameras through COLMAP, scored
# with asserted bounds) and its refusals; skipped (77) without colmap.
add_test(NAME reconstruct_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/reconstruct_test.py ${PROJECT_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(reconstruct_test PROPERTIES LABELS integration TIMEOUT 900 SKIP_RETURN_CODE 77)
