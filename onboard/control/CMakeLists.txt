# Controllers that turn a flat reference into the rate-mode setpoint a flight controller takes.
add_library(aeroact_control STATIC src/geometric.cpp src/box_lqr.cpp src/ommpc.cpp)
target_include_directories(aeroact_control PUBLIC include)
target_link_libraries(aeroact_control PUBLIC aeroact_trajectory PRIVATE aeroact_config aeroact_warnings)
