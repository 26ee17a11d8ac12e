# The typed DDS API (node.hpp) and its two vendor backends. Both backends are always built;
# which one a node uses is chosen at run time (transport.implementation / AEROACT_DDS_IMPLEMENTATION).
add_library(aeroact_transport STATIC
  src/common.cpp
  src/node.cpp
  src/fastdds_backend.cpp
  src/cyclonedds_backend.cpp)
target_include_directories(aeroact_transport PUBLIC include)
target_link_libraries(aeroact_transport
  PUBLIC fastcdr aeroact_config aeroact_time aeroact_messages
  PRIVATE fastrtps CycloneDDS::ddsc aeroact_log aeroact_warnings)
set_target_properties(aeroact_transport PROPERTIES POSITION_INDEPENDENT_CODE ON)
