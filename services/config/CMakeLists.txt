# The defaults file is compiled in, so every program knows every key without files on disk.
set(defaults_cpp ${AEROACT_GENERATED_DIR}/config/embedded_defaults.cpp)
add_custom_command(
  OUTPUT ${defaults_cpp}
  COMMAND ${CMAKE_COMMAND} -DIN=${AEROACT_CONFIG_DIR}/defaults.yaml -DOUT=${defaults_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_defaults.cmake
  DEPENDS ${AEROACT_CONFIG_DIR}/defaults.yaml ${CMAKE_CURRENT_SOURCE_DIR}/embed_defaults.cmake
  VERBATIM)
add_library(aeroact_config STATIC src/config.cpp ${defaults_cpp})
target_include_directories(aeroact_config PUBLIC include)
target_link_libraries(aeroact_config PUBLIC yaml-cpp PRIVATE aeroact_warnings)
set_target_properties(aeroact_config PROPERTIES POSITION_INDEPENDENT_CODE ON)
