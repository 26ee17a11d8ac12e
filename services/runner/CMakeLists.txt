# The common main of the long-running DDS processes (flags, signals, config, node, exit codes).
add_library(aeroact_runner STATIC src/runner.cpp)
target_include_directories(aeroact_runner PUBLIC include)
target_link_libraries(aeroact_runner PUBLIC aeroact_transport aeroact_config aeroact_cli PRIVATE aeroact_topics aeroact_warnings)
