# Motion-capture clients without vendor SDKs: NatNet (OptiTrack Motive) and VRPN (Vicon Tracker,
# Motive) codecs and clients, the PoseStamped output and the axis conventions they share.
find_package(Eigen3 REQUIRED NO_MODULE)
add_library(aeroact_mocap STATIC src/natnet_codec.cpp src/server_clock.cpp src/axes.cpp src/natnet_client.cpp
  src/vrpn_codec.cpp)
target_include_directories(aeroact_mocap PUBLIC include)
target_link_libraries(aeroact_mocap PUBLIC Eigen3::Eigen PRIVATE aeroact_link aeroact_config aeroact_log aeroact_time aeroact_warnings)

add_library(aeroact_mocap_node STATIC src/pose_output.cpp src/natnet_node.cpp src/vrpn_client.cpp)
target_link_libraries(aeroact_mocap_node PUBLIC aeroact_mocap aeroact_transport aeroact_messages
  PRIVATE aeroact_link aeroact_topics aeroact_time aeroact_config aeroact_log aeroact_warnings)

add_executable(aeroact-mocap-natnet src/natnet_main.cpp)
target_link_libraries(aeroact-mocap-natnet PRIVATE aeroact_mocap_node aeroact_runner aeroact_config aeroact_warnings)

add_executable(aeroact-mocap-vrpn src/vrpn_main.cpp)
target_link_libraries(aeroact-mocap-vrpn PRIVATE aeroact_mocap_node aeroact_runner aeroact_config aeroact_warnings)
