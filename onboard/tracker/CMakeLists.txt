# The tracker: chunk hand-off (trajectory manager), OM-MPC with the geometric fallback, process.
add_library(aeroact_tracker STATIC src/handoff.cpp src/tracker.cpp src/delivery.cpp)
target_include_directories(aeroact_tracker PUBLIC include)
target_link_libraries(aeroact_tracker PUBLIC aeroact_trajectory aeroact_control PRIVATE aeroact_control_config aeroact_trajectory_config aeroact_config aeroact_warnings)

add_library(aeroact_tracker_node STATIC src/node.cpp)
target_link_libraries(aeroact_tracker_node PUBLIC aeroact_tracker aeroact_transport aeroact_topics aeroact_messages aeroact_time
  PRIVATE aeroact_config aeroact_log aeroact_warnings)

add_executable(aeroact-tracker src/tracker_main.cpp)
target_link_libraries(aeroact-tracker PRIVATE aeroact_tracker_node aeroact_runner aeroact_warnings)
