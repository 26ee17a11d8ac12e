# Part of the host frozen: which CPUs ran nothing of this process lately (a virtual CPU the
# hypervisor stopped, a CPU a real-time task hogs), and, for fault injection, such a freeze made.
add_library(aeroact_host STATIC src/cpu_witness.cpp src/cpu_starve.cpp)
target_include_directories(aeroact_host PUBLIC include)
target_link_libraries(aeroact_host PRIVATE aeroact_warnings)
