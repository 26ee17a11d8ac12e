# Demonstrations for a learned policy: the expert's episodes with the camera, labelled from the
# flown trajectory, written to HDF5 (libhdf5's C API, kept inside hdf5.cpp).
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(aeroact_hdf5 STATIC src/hdf5.cpp)
target_include_directories(aeroact_hdf5 PUBLIC include)
target_include_directories(aeroact_hdf5 SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(aeroact_hdf5 PRIVATE ${HDF5_C_LIBRARIES} aeroact_warnings)

add_library(aeroact_dataset STATIC src/collect.cpp src/plan.cpp)
target_include_directories(aeroact_dataset PUBLIC include)
target_link_libraries(aeroact_dataset PUBLIC aeroact_hdf5 aeroact_mission_eval aeroact_trajectory
  PRIVATE aeroact_world aeroact_config aeroact_json aeroact_warnings)

add_executable(aeroact-dataset src/dataset_main.cpp)
target_link_libraries(aeroact-dataset PRIVATE aeroact_dataset aeroact_learned aeroact_learned_settings aeroact_cli
  aeroact_config aeroact_trajectory_config aeroact_sim aeroact_warnings)
target_compile_definitions(aeroact-dataset PRIVATE AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
