# aeroact-latency: statistics of the tracker's LatencyReports, the live view and PNG reports.
# OpenCV's variables come from offboard/CMakeLists.txt (cached find results).
add_library(aeroact_latency STATIC src/stats.cpp src/plot.cpp src/report.cpp)
target_include_directories(aeroact_latency PUBLIC include)
target_include_directories(aeroact_latency SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_link_libraries(aeroact_latency
  PUBLIC aeroact_messages aeroact_recording
  PRIVATE aeroact_transport aeroact_time ${OPENCV_imgcodecs_LIBRARY} ${OPENCV_imgproc_LIBRARY} ${OPENCV_core_LIBRARY}
          aeroact_warnings)

add_executable(aeroact-latency src/latency_main.cpp)
target_link_libraries(aeroact-latency PRIVATE aeroact_latency aeroact_transport aeroact_topics aeroact_cli aeroact_config aeroact_warnings)
