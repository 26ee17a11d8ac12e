# Benchmarks: run on demand (never from ctest); they print figures.
add_executable(aeroact-bench-transport transport_bench.cpp)
target_link_libraries(aeroact-bench-transport PRIVATE aeroact_transport aeroact_messages aeroact_process aeroact_warnings)

add_executable(aeroact-bench-sim sim_bench.cpp)
target_link_libraries(aeroact-bench-sim PRIVATE aeroact_sim aeroact_sim_render aeroact_config aeroact_warnings)
target_compile_definitions(aeroact-bench-sim PRIVATE AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(aeroact-bench-tracker tracker_bench.cpp)
target_link_libraries(aeroact-bench-tracker PRIVATE aeroact_sim_tracking aeroact_config aeroact_warnings)
