# Safety monitor: flight modes, failsafe triggers, guard controller, and its process.
add_library(aeroact_safety STATIC src/monitor.cpp)
target_include_directories(aeroact_safety PUBLIC include)
target_link_libraries(aeroact_safety PUBLIC aeroact_control aeroact_control_config aeroact_estimation aeroact_trajectory
  PRIVATE aeroact_messages aeroact_config aeroact_warnings)

add_library(aeroact_safety_node STATIC src/node.cpp)
target_link_libraries(aeroact_safety_node PUBLIC aeroact_safety aeroact_host aeroact_transport aeroact_topics aeroact_messages aeroact_time
  PRIVATE aeroact_config aeroact_log aeroact_warnings)

add_executable(aeroact-safety src/safety_main.cpp)
target_link_libraries(aeroact-safety PRIVATE aeroact_safety_node aeroact_runner aeroact_warnings)
