# A stand-in for a Betaflight flight controller's MSP port (the MSP bridge's tests, a bench
# without hardware).
add_executable(aeroact-fake-betaflight src/fake_betaflight_main.cpp)
target_link_libraries(aeroact-fake-betaflight PRIVATE aeroact_fc aeroact_link aeroact_time aeroact_warnings)
