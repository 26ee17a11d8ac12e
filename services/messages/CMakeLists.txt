# The message library: C++ types generated from idl/*.idl. fastddsgen writes the classes and
# their CDR code (only <pkg>.cxx is compiled: the transport brings its own type support, so the
# generated PubSubTypes are not needed); cmake/msggen.py checks the interop rules and writes the
# aliases (geometry_msgs::msg::PoseStamped), the list of all types and the random fillers.
file(GLOB AEROACT_IDL_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/idl/*.idl)
list(SORT AEROACT_IDL_FILES)

set(fastdds_out ${AEROACT_GENERATED_DIR}/fastdds)
set(msg_out ${AEROACT_GENERATED_DIR}/msg)
set(type_sources)
set(alias_headers)
foreach(idl ${AEROACT_IDL_FILES})
  get_filename_component(pkg ${idl} NAME_WE)
  list(APPEND type_sources ${fastdds_out}/${pkg}.cxx)
  list(APPEND alias_headers ${msg_out}/aeroact/msg/${pkg}.hpp)
endforeach()

add_custom_command(
  OUTPUT ${type_sources}
  COMMAND ${CMAKE_COMMAND} -DFASTDDSGEN=${FASTDDSGEN} -DOUT=${fastdds_out}
          -DINCLUDE=${CMAKE_SOURCE_DIR}/idl "-DIDL=${AEROACT_IDL_FILES}"
          -P ${CMAKE_SOURCE_DIR}/cmake/run_fastddsgen.cmake
  DEPENDS ${AEROACT_IDL_FILES} ${CMAKE_SOURCE_DIR}/cmake/run_fastddsgen.cmake
  COMMENT "fastddsgen: idl/*.idl"
  VERBATIM)

add_custom_command(
  OUTPUT ${alias_headers} ${msg_out}/aeroact/msg/all.hpp ${msg_out}/aeroact/msg/random_fill.hpp
         ${msg_out}/aeroact/msg/random_fill.cpp ${msg_out}/aeroact/msg/schemas.cpp
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/cmake/msggen.py --out ${msg_out} ${AEROACT_IDL_FILES}
  DEPENDS ${AEROACT_IDL_FILES} ${CMAKE_SOURCE_DIR}/cmake/msggen.py
  COMMENT "msggen: checking idl/*.idl and writing message headers"
  VERBATIM)

add_library(aeroact_messages STATIC ${type_sources} ${alias_headers})
set_source_files_properties(${type_sources} PROPERTIES COMPILE_OPTIONS "-w")
# SYSTEM: the generated headers are not ours to keep warning-free.
target_include_directories(aeroact_messages SYSTEM PUBLIC ${fastdds_out} ${msg_out})
target_link_libraries(aeroact_messages PUBLIC fastcdr)
# Hand-written helpers beside the generated types (aeroact/msg/eigen.hpp).
target_include_directories(aeroact_messages PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The generated headers include <fastrtps/utils/fixed_size_string.hpp> (header only).
target_include_directories(aeroact_messages SYSTEM PUBLIC $<TARGET_PROPERTY:fastrtps,INTERFACE_INCLUDE_DIRECTORIES>)
set_target_properties(aeroact_messages PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The IDL text of each type (recordings embed it as the schema).
add_library(aeroact_message_schemas STATIC ${msg_out}/aeroact/msg/schemas.cpp)
target_include_directories(aeroact_message_schemas PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_target_properties(aeroact_message_schemas PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Random message content for tests and benchmarks (generated from the same IDL).
add_library(aeroact_messages_testing STATIC ${msg_out}/aeroact/msg/random_fill.cpp)
set_source_files_properties(${msg_out}/aeroact/msg/random_fill.cpp PROPERTIES COMPILE_OPTIONS "-w")
target_include_directories(aeroact_messages_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aeroact_messages_testing PUBLIC aeroact_messages)

# PX4's messages (idl/px4/*.idl), for the PX4 bridge and its tests only: kept out of the
# stack's own message set (no aliases, no random fillers, not in every process's include path).
file(GLOB AEROACT_PX4_IDL_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/idl/px4/*.idl)
list(SORT AEROACT_PX4_IDL_FILES)
set(px4_out ${AEROACT_GENERATED_DIR}/px4)
set(px4_sources)
foreach(idl ${AEROACT_PX4_IDL_FILES})
  get_filename_component(pkg ${idl} NAME_WE)
  list(APPEND px4_sources ${px4_out}/${pkg}.cxx)
endforeach()
add_custom_command(
  OUTPUT ${px4_sources}
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/cmake/msggen.py --out ${px4_out} --check-only
          ${AEROACT_PX4_IDL_FILES}
  COMMAND ${CMAKE_COMMAND} -DFASTDDSGEN=${FASTDDSGEN} -DOUT=${px4_out}
          -DINCLUDE=${CMAKE_SOURCE_DIR}/idl/px4 "-DIDL=${AEROACT_PX4_IDL_FILES}"
          -P ${CMAKE_SOURCE_DIR}/cmake/run_fastddsgen.cmake
  DEPENDS ${AEROACT_PX4_IDL_FILES} ${CMAKE_SOURCE_DIR}/cmake/run_fastddsgen.cmake ${CMAKE_SOURCE_DIR}/cmake/msggen.py
  COMMENT "fastddsgen: idl/px4/*.idl"
  VERBATIM)
add_library(aeroact_px4_messages STATIC ${px4_sources})
set_source_files_properties(${px4_sources} PROPERTIES COMPILE_OPTIONS "-w")
target_include_directories(aeroact_px4_messages SYSTEM PUBLIC ${px4_out})
target_link_libraries(aeroact_px4_messages PUBLIC fastcdr)
target_include_directories(aeroact_px4_messages SYSTEM PUBLIC $<TARGET_PROPERTY:fastrtps,INTERFACE_INCLUDE_DIRECTORIES>)
