# The stack's topics, declared once (topics.def): typed constants for the nodes, the catalog
# for the recorder and tools.
add_library(aeroact_topics STATIC src/topics.cpp)
target_include_directories(aeroact_topics PUBLIC include)
target_link_libraries(aeroact_topics PUBLIC aeroact_transport PRIVATE aeroact_warnings)
