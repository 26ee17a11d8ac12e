# aeroact-faults: the fault matrix, SITL missions of the whole stack with faults injected.
add_library(aeroact_faults STATIC src/matrix.cpp src/hostile.cpp src/runner.cpp)
target_include_directories(aeroact_faults PUBLIC include)
target_link_libraries(aeroact_faults
  PUBLIC aeroact_messages aeroact_trajectory
  PRIVATE aeroact_launch aeroact_transport aeroact_topics aeroact_process aeroact_trajectory_config aeroact_config aeroact_time
    aeroact_host yaml-cpp aeroact_warnings)

add_executable(aeroact-faults src/faults_main.cpp)
target_link_libraries(aeroact-faults PRIVATE aeroact_faults aeroact_process aeroact_cli aeroact_config aeroact_warnings)
# The programs a flight starts.
add_dependencies(aeroact-faults aeroact-launch aeroact-sim aeroact-estimator aeroact-safety aeroact-tracker
  aeroact-inference-sitl)
