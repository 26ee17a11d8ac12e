# Clock offset and drift between hosts from NTP-style exchanges (min-RTT filtering, steps).
add_library(aeroact_clocksync STATIC src/offset_estimator.cpp)
target_include_directories(aeroact_clocksync PUBLIC include)
target_link_libraries(aeroact_clocksync PRIVATE aeroact_warnings)
