# Benchmarks: run on demand (never from ctest); they print figures.
add_executable(aeroact-bench-transport transport_bench.cpp)
target_link_libraries(aeroact-bench-transport PRIVATE aeroact_transport aeroact_messages aeroact_process aeroact_warnings)
