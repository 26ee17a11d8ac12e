# Command-line handling shared by every program (header only).
add_library(aeroact_cli INTERFACE)
target_include_directories(aeroact_cli INTERFACE include)
target_link_libraries(aeroact_cli INTERFACE aeroact_config)
