add_library(aeroact_dds_exchange STATIC src/exchange.cpp)
target_include_directories(aeroact_dds_exchange PUBLIC include)
target_link_libraries(aeroact_dds_exchange PUBLIC aeroact_transport aeroact_messages_testing PRIVATE aeroact_log aeroact_warnings)

add_executable(aeroact-dds-peer src/peer_main.cpp)
target_link_libraries(aeroact-dds-peer PRIVATE aeroact_dds_exchange aeroact_config aeroact_log aeroact_warnings)

add_executable(aeroact-dds-demo src/demo_main.cpp)
target_link_libraries(aeroact-dds-demo PRIVATE aeroact_process aeroact_warnings)
