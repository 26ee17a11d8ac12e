# Controllers that turn a flat reference into the rate-mode setpoint a flight controller takes.
add_library(aeroact_control STATIC src/geometric.cpp src/box_lqr.cpp src/ommpc.cpp)
target_include_directories(aeroact_control PUBLIC include)
target_link_libraries(aeroact_control PUBLIC aeroact_trajectory PRIVATE aeroact_warnings)
# Its parameters from the configuration (control.geometric, tracker.mpc): kept apart so the
# control library itself does not link the configuration.
add_library(aeroact_control_config STATIC src/config.cpp)
target_link_libraries(aeroact_control_config PUBLIC aeroact_control PRIVATE aeroact_config aeroact_warnings)
