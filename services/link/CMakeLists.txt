# Byte links to devices outside DDS: UDP sockets (unicast, multicast), TCP streams, serial ports
# (termios) and pseudo-terminals. The mocap clients and the flight-controller bridges use them.
add_library(aeroact_link STATIC src/udp.cpp src/stream.cpp src/custom_baud.cpp)
target_include_directories(aeroact_link PUBLIC include)
target_link_libraries(aeroact_link PRIVATE aeroact_time aeroact_warnings)
