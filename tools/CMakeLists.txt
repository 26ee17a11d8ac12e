add_subdirectory(chunk)
add_subdirectory(sim)
add_subdirectory(dds_demo)
add_subdirectory(bench)
