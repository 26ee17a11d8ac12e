# Benchmarks: run on demand (never from ctest); they print figures. The tracker's also in the
# onboard-only (arm64) build: its tick time on the board, or under qemu-user.
add_executable(aeroact-bench-tracker tracker_bench.cpp)
target_link_libraries(aeroact-bench-tracker PRIVATE aeroact_sim_tracking aeroact_config aeroact_warnings)
if(AEROACT_ONBOARD_ONLY)
  return()
endif()

add_executable(aeroact-bench-transport transport_bench.cpp bare_fastdds.cpp)
target_link_libraries(aeroact-bench-transport PRIVATE aeroact_transport aeroact_messages aeroact_process fastrtps
  aeroact_warnings)

add_executable(aeroact-bench-sim sim_bench.cpp)
target_link_libraries(aeroact-bench-sim PRIVATE aeroact_sim aeroact_sim_render aeroact_config aeroact_warnings)
target_compile_definitions(aeroact-bench-sim PRIVATE AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")


add_executable(aeroact-bench-inference inference_bench.cpp)
target_include_directories(aeroact-bench-inference SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_link_libraries(aeroact-bench-inference PRIVATE aeroact_inference_node aeroact_worker_client aeroact_learned aeroact_process
  aeroact_config ${OPENCV_imgcodecs_LIBRARY} ${OPENCV_imgproc_LIBRARY} ${OPENCV_core_LIBRARY} aeroact_warnings)
target_compile_definitions(aeroact-bench-inference PRIVATE AEROACT_PYTHON_DIR="${CMAKE_BINARY_DIR}/python"
  AEROACT_WORKER_PYTHON="${AEROACT_WORKER_PYTHON}")
add_dependencies(aeroact-bench-inference aeroact_worker_python)
