add_subdirectory(unit)
add_subdirectory(dds)
add_subdirectory(integration)
add_subdirectory(bench)
