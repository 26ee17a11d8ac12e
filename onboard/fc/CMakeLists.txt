# Flight-controller bridges: what fc/command becomes on a real FC. MSP (Betaflight) codec, the
# Betaflight RC mapping, the thrust map and the command guard the bridges share, the MSP bridge.
find_package(Eigen3 REQUIRED NO_MODULE)
add_library(aeroact_fc STATIC src/msp.cpp src/thrust_map.cpp src/betaflight.cpp src/command_guard.cpp)
target_include_directories(aeroact_fc PUBLIC include)
target_link_libraries(aeroact_fc PUBLIC Eigen3::Eigen aeroact_messages PRIVATE aeroact_config aeroact_time aeroact_warnings)

add_library(aeroact_fc_msp STATIC src/msp_bridge.cpp)
target_link_libraries(aeroact_fc_msp PUBLIC aeroact_fc aeroact_link aeroact_transport aeroact_messages
  PRIVATE aeroact_topics aeroact_time aeroact_config aeroact_log aeroact_warnings)

add_executable(aeroact-fc-msp src/msp_main.cpp)
target_link_libraries(aeroact-fc-msp PRIVATE aeroact_fc_msp aeroact_runner aeroact_config aeroact_warnings)
