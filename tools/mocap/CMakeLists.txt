# A stand-in for OptiTrack Motive: the tests' fake NatNet server and the simulator's NatNet adapter.
add_library(aeroact_natnet_server STATIC src/natnet_server.cpp)
target_include_directories(aeroact_natnet_server PUBLIC include)
target_link_libraries(aeroact_natnet_server PUBLIC aeroact_mocap aeroact_link PRIVATE aeroact_log aeroact_time aeroact_warnings)

add_executable(aeroact-natnet-server src/natnet_server_main.cpp)
target_link_libraries(aeroact-natnet-server PRIVATE aeroact_natnet_server aeroact_runner aeroact_transport
  aeroact_topics aeroact_messages aeroact_time aeroact_log aeroact_warnings)

add_executable(aeroact-vrpn-server src/vrpn_server_main.cpp)
target_link_libraries(aeroact-vrpn-server PRIVATE aeroact_natnet_server aeroact_mocap aeroact_link aeroact_time aeroact_warnings)
