# Flight recording: our MCAP writer/reader, the topic catalog, the DDS recorder and replay.
add_library(aeroact_recording STATIC src/mcap.cpp src/catalog.cpp src/recorder.cpp src/replay.cpp)
target_include_directories(aeroact_recording PUBLIC include)
target_link_libraries(aeroact_recording
  PUBLIC aeroact_transport aeroact_messages
  PRIVATE aeroact_topics aeroact_message_schemas aeroact_config aeroact_time aeroact_warnings)
