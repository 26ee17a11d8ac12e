# Header only: the JSON string escaping our result and dataset writers share.
add_library(aeroact_json INTERFACE)
target_include_directories(aeroact_json INTERFACE include)
