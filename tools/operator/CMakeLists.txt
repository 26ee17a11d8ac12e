# aeroact-operator: the operator's command line to the safety monitor.
add_executable(aeroact-operator src/operator_main.cpp)
target_link_libraries(aeroact-operator PRIVATE aeroact_transport aeroact_topics aeroact_messages aeroact_time aeroact_cli
  aeroact_warnings)
