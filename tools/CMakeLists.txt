add_subdirectory(dds_demo)
add_subdirectory(bench)
