# Link impairment for the two-host test bed: a delay line (library, unit-tested) and the NFQUEUE
# program around it (libnetfilter-queue-dev; without it the program is not built and the
# impaired-link tests say so).
add_library(aeroact_impair STATIC src/delay_line.cpp)
target_include_directories(aeroact_impair PUBLIC include)
target_link_libraries(aeroact_impair PRIVATE aeroact_warnings)

find_library(AEROACT_NFQ_LIB netfilter_queue)
find_library(AEROACT_NFNL_LIB nfnetlink)
find_path(AEROACT_NFQ_INCLUDE libnetfilter_queue/libnetfilter_queue.h)
if(AEROACT_NFQ_LIB AND AEROACT_NFNL_LIB AND AEROACT_NFQ_INCLUDE)
  add_executable(aeroact-link-impair src/link_impair_main.cpp)
  target_include_directories(aeroact-link-impair PRIVATE ${AEROACT_NFQ_INCLUDE})
  target_link_libraries(aeroact-link-impair PRIVATE aeroact_impair ${AEROACT_NFQ_LIB} ${AEROACT_NFNL_LIB} aeroact_warnings)
else()
  message(STATUS "libnetfilter-queue-dev not found: aeroact-link-impair is not built")
endif()
