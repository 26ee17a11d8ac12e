# Action space and quintic trajectory core: the contract between policy and tracker, shared by
# every component that builds, checks or follows a chunk.
find_package(Eigen3 REQUIRED NO_MODULE)
add_library(aeroact_trajectory STATIC
  src/quintic.cpp src/frames.cpp src/action.cpp src/chunk.cpp src/flatness.cpp src/validity.cpp
  src/guidance.cpp src/so3.cpp src/execution.cpp)
target_include_directories(aeroact_trajectory PUBLIC include)
target_link_libraries(aeroact_trajectory PUBLIC Eigen3::Eigen PRIVATE aeroact_warnings)
# The `trajectory` section (and vehicle.gravity) from the configuration: kept apart so the
# trajectory library itself does not link the configuration.
add_library(aeroact_trajectory_config STATIC src/settings.cpp)
target_link_libraries(aeroact_trajectory_config PUBLIC aeroact_trajectory PRIVATE aeroact_config aeroact_warnings)
