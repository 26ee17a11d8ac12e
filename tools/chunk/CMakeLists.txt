# aeroact-chunk: a chunk's reference samples and validity, over a small library its tests use.
add_library(aeroact_chunk_tool STATIC src/chunk_file.cpp)
target_include_directories(aeroact_chunk_tool PUBLIC include)
target_link_libraries(aeroact_chunk_tool PUBLIC aeroact_trajectory PRIVATE yaml-cpp aeroact_warnings)

add_executable(aeroact-chunk src/chunk_main.cpp)
target_link_libraries(aeroact-chunk PRIVATE aeroact_chunk_tool aeroact_trajectory_config aeroact_config aeroact_warnings)
