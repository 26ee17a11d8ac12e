add_subdirectory(control)
add_subdirectory(estimation)
add_subdirectory(safety)
add_subdirectory(tracker)
