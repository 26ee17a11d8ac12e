# Batch evaluation of the flight stack's libraries (no DDS): the paper's tables over guidance,
# latency and compensation.
add_library(aeroact_mission_eval STATIC src/mission_eval.cpp)
target_include_directories(aeroact_mission_eval PUBLIC include)
target_link_libraries(aeroact_mission_eval PUBLIC aeroact_sampler aeroact_sim aeroact_tracker aeroact_observation
  PRIVATE aeroact_expert aeroact_inference_node aeroact_sim_render aeroact_tracker_node aeroact_config aeroact_warnings)

add_executable(aeroact-mission-eval src/mission_eval_main.cpp)
target_link_libraries(aeroact-mission-eval PRIVATE aeroact_mission_eval aeroact_learned aeroact_learned_settings aeroact_cli
  aeroact_config aeroact_warnings)
target_compile_definitions(aeroact-mission-eval PRIVATE AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
