# Flight-controller bridges: what fc/command becomes on a real FC. MSP (Betaflight) codec, the
# Betaflight RC mapping, the thrust map, the command guard, the ENU/NED frames and PX4's topic
# names the bridges share; the MSP bridge; the PX4 bridge (DDS, idl/px4).
find_package(Eigen3 REQUIRED NO_MODULE)
add_library(aeroact_fc STATIC src/msp.cpp src/crsf.cpp src/thrust_map.cpp src/betaflight.cpp src/command_guard.cpp
  src/px4_frames.cpp src/px4_topics.cpp)
target_include_directories(aeroact_fc PUBLIC include)
target_link_libraries(aeroact_fc PUBLIC Eigen3::Eigen aeroact_messages PRIVATE aeroact_config aeroact_time aeroact_warnings)

add_library(aeroact_fc_msp STATIC src/msp_bridge.cpp)
target_link_libraries(aeroact_fc_msp PUBLIC aeroact_fc aeroact_link aeroact_transport aeroact_messages
  PRIVATE aeroact_topics aeroact_time aeroact_config aeroact_log aeroact_warnings)

add_executable(aeroact-fc-msp src/msp_main.cpp)
target_link_libraries(aeroact-fc-msp PRIVATE aeroact_fc_msp aeroact_runner aeroact_config aeroact_warnings)

add_library(aeroact_fc_px4 STATIC src/px4_bridge.cpp)
target_link_libraries(aeroact_fc_px4 PUBLIC aeroact_fc aeroact_px4_messages aeroact_transport aeroact_messages
  PRIVATE aeroact_topics aeroact_time aeroact_config aeroact_log aeroact_warnings)

add_executable(aeroact-fc-px4 src/px4_main.cpp)
target_link_libraries(aeroact-fc-px4 PRIVATE aeroact_fc_px4 aeroact_runner aeroact_config aeroact_warnings)
