# Flight recording CLIs over services/recording.
foreach(tool record replay mcap_info)
  string(REPLACE "_" "-" exe "aeroact-${tool}")
  add_executable(${exe} src/${tool}_main.cpp)
  target_link_libraries(${exe} PRIVATE aeroact_recording aeroact_cli aeroact_config aeroact_warnings)
endforeach()
