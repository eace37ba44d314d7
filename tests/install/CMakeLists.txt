# The installed CMake package, used as a user would (cmake/VantageInstall.cmake), on a domain of a
# block no other test holds meanwhile (auto: tests/test_domains.hpp says the ranges).
add_test(NAME install_package_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} auto)
set_tests_properties(install_package_test PROPERTIES LABELS install TIMEOUT 600)

# The core builds for 64-bit ARM (skipped, exit 77, without Debian's aarch64 cross compiler).
add_test(NAME core_builds_for_arm64 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cross_arm64.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(core_builds_for_arm64 PROPERTIES LABELS install TIMEOUT 600 SKIP_RETURN_CODE 77)
