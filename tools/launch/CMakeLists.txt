# The launcher: a process set from one YAML file, started, watched and stopped by policy.
add_library(aeroact_launch STATIC src/launcher.cpp)
target_include_directories(aeroact_launch PUBLIC include)
target_link_libraries(aeroact_launch PUBLIC aeroact_process PRIVATE yaml-cpp aeroact_warnings)

add_executable(aeroact-launch src/launch_main.cpp)
target_link_libraries(aeroact-launch PRIVATE aeroact_launch aeroact_warnings)
