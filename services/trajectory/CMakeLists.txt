# Action space and quintic trajectory core: the contract between policy and tracker, shared by
# every component that builds, checks or follows a chunk.
find_package(Eigen3 REQUIRED NO_MODULE)
add_library(aeroact_trajectory STATIC
  src/quintic.cpp src/frames.cpp src/action.cpp src/chunk.cpp src/flatness.cpp src/validity.cpp
  src/guidance.cpp src/settings.cpp src/so3.cpp src/execution.cpp)
target_include_directories(aeroact_trajectory PUBLIC include)
target_link_libraries(aeroact_trajectory PUBLIC Eigen3::Eigen PRIVATE aeroact_config aeroact_warnings)
