# State estimation: ESKF on SO(3) (IMU + mocap) and the mocap-only filter.
add_library(aeroact_estimation STATIC src/eskf.cpp src/mocap_filter.cpp src/estimator.cpp)
target_include_directories(aeroact_estimation PUBLIC include)
find_package(Eigen3 REQUIRED NO_MODULE)
target_link_libraries(aeroact_estimation PUBLIC Eigen3::Eigen PRIVATE aeroact_trajectory aeroact_config aeroact_warnings)

add_library(aeroact_estimation_node STATIC src/node.cpp)
target_link_libraries(aeroact_estimation_node PUBLIC aeroact_estimation aeroact_transport aeroact_topics aeroact_messages
  PRIVATE aeroact_time aeroact_trajectory aeroact_config aeroact_log aeroact_warnings)

add_executable(aeroact-estimator src/estimator_main.cpp)
target_link_libraries(aeroact-estimator PRIVATE aeroact_estimation_node aeroact_runner aeroact_warnings)
