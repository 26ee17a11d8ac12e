# The world a mission flies in: scene geometry, named objects, scenarios (YAML) and target
# paths. Below both the simulator (tools/sim) and the SITL expert (offboard/expert).
find_package(Eigen3 REQUIRED NO_MODULE)
add_library(aeroact_world STATIC src/scene.cpp src/scenario.cpp)
target_include_directories(aeroact_world PUBLIC include)
target_link_libraries(aeroact_world PUBLIC Eigen3::Eigen PRIVATE yaml-cpp aeroact_warnings)
