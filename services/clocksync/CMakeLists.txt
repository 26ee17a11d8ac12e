# Clock offset and drift between hosts from NTP-style exchanges (min-RTT filtering, steps).
add_library(aeroact_clocksync STATIC src/offset_estimator.cpp)
target_include_directories(aeroact_clocksync PUBLIC include)
target_link_libraries(aeroact_clocksync PRIVATE aeroact_warnings)

find_package(Eigen3 REQUIRED NO_MODULE)  # config/checked.hpp reads vectors
add_library(aeroact_clocksync_node STATIC src/node.cpp)
target_link_libraries(aeroact_clocksync_node PUBLIC aeroact_clocksync aeroact_transport aeroact_topics aeroact_messages aeroact_time
  PRIVATE aeroact_config aeroact_log Eigen3::Eigen aeroact_warnings)
