# Time bases (system and simulation clocks) and stamp conversions.
add_library(aeroact_time STATIC src/time.cpp)
target_include_directories(aeroact_time PUBLIC include)
target_link_libraries(aeroact_time PUBLIC aeroact_messages PRIVATE aeroact_warnings)
