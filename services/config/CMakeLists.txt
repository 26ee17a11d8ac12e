# The defaults file is compiled in, so every program knows every key without files on disk;
# the sections it declares in .params files (params.hpp) are expanded into it.
file(GLOB_RECURSE AEROACT_PARAMS_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/services/*.params
  ${CMAKE_SOURCE_DIR}/onboard/*.params ${CMAKE_SOURCE_DIR}/offboard/*.params ${CMAKE_SOURCE_DIR}/tools/*.params)
set(defaults_cpp ${AEROACT_GENERATED_DIR}/config/embedded_defaults.cpp)
add_custom_command(
  OUTPUT ${defaults_cpp}
  COMMAND ${CMAKE_COMMAND} -DIN=${AEROACT_CONFIG_DIR}/defaults.yaml -DOUT=${defaults_cpp} -DROOT=${CMAKE_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_defaults.cmake
  DEPENDS ${AEROACT_CONFIG_DIR}/defaults.yaml ${CMAKE_CURRENT_SOURCE_DIR}/embed_defaults.cmake ${AEROACT_PARAMS_FILES}
  VERBATIM)
add_library(aeroact_config STATIC src/config.cpp src/checked.cpp src/params.cpp ${defaults_cpp})
target_include_directories(aeroact_config PUBLIC include)
find_package(Eigen3 REQUIRED NO_MODULE)
target_link_libraries(aeroact_config PUBLIC yaml-cpp Eigen3::Eigen PRIVATE aeroact_warnings)
set_target_properties(aeroact_config PROPERTIES POSITION_INDEPENDENT_CODE ON)
