# The tracker: chunk hand-off (trajectory manager), OM-MPC with the geometric fallback, process.
add_library(aeroact_tracker STATIC src/handoff.cpp src/tracker.cpp)
target_include_directories(aeroact_tracker PUBLIC include)
target_link_libraries(aeroact_tracker PUBLIC aeroact_trajectory aeroact_control PRIVATE aeroact_config aeroact_warnings)
