# SITL simulator: a transport-free library (dynamics, flight controller, sensors, metrics,
# batch runner; the scene and scenarios are services/world), the renderer (OSMesa + libturbojpeg) kept in its own
# library, and the processes: aeroact-sim (DDS), aeroact-sim-pilot, aeroact-sim-eval.
add_library(aeroact_sim STATIC src/vehicle.cpp src/flight_controller.cpp src/camera.cpp
  src/sensors.cpp src/metrics.cpp src/simulator.cpp src/pilot.cpp src/wire.cpp src/batch.cpp src/fleet.cpp)
target_include_directories(aeroact_sim PUBLIC include)
target_link_libraries(aeroact_sim PUBLIC aeroact_world aeroact_trajectory aeroact_control aeroact_control_config aeroact_messages aeroact_time
  PRIVATE aeroact_config aeroact_json yaml-cpp aeroact_warnings)

# Closed-loop tracking runs (tracker + simulator, batch): for tests and aeroact-bench-tracker.
add_library(aeroact_sim_tracking STATIC src/tracking_run.cpp)
target_include_directories(aeroact_sim_tracking PUBLIC include)
target_link_libraries(aeroact_sim_tracking PUBLIC aeroact_sim aeroact_tracker PRIVATE aeroact_warnings)
if(AEROACT_ONBOARD_ONLY)
  return()
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)

add_library(aeroact_sim_render STATIC src/renderer.cpp)
target_include_directories(aeroact_sim_render PUBLIC include)
target_link_libraries(aeroact_sim_render PUBLIC aeroact_sim PRIVATE PkgConfig::OSMESA PkgConfig::TURBOJPEG aeroact_warnings)

add_library(aeroact_sim_node STATIC src/node.cpp src/pilot_node.cpp)
target_include_directories(aeroact_sim_node PUBLIC include)
target_link_libraries(aeroact_sim_node PUBLIC aeroact_sim aeroact_sim_render aeroact_transport aeroact_topics
  PRIVATE aeroact_config aeroact_log aeroact_warnings)

foreach(program sim sim-pilot sim-eval)
  string(REPLACE "sim-" "" stem ${program})
  if(program STREQUAL "sim")
    set(stem sim)
  endif()
  add_executable(aeroact-${program} src/${stem}_main.cpp)
  target_link_libraries(aeroact-${program} PRIVATE aeroact_sim_node aeroact_runner aeroact_cli aeroact_log aeroact_warnings)
  target_compile_definitions(aeroact-${program} PRIVATE AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endforeach()

