# Safety monitor: flight modes, failsafe triggers, guard controller, and its process.
add_library(aeroact_safety STATIC src/monitor.cpp)
target_include_directories(aeroact_safety PUBLIC include)
target_link_libraries(aeroact_safety PUBLIC aeroact_control aeroact_estimation aeroact_trajectory
  PRIVATE aeroact_messages aeroact_config aeroact_warnings)
