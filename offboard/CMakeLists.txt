# Offboard: the inference service and what it is built from.
#   sampler/      flow-matching sampler, guidance (self, RTC), analytic mixture fields
#   observation/  strided frame history, JPEG decoding, the observation a model sees
#   model/        the model interface and in-process models
#   worker/       the ZeroMQ + Protobuf model-worker protocol: C++ client, Python worker package
#   inference/    the service (engine, DDS node, aeroact-inference)

# OpenCV: Debian's libopencv-{core,imgproc,imgcodecs}-dev ship no CMake package without the
# whole libopencv-dev, so the three libraries are found directly.
find_package(Eigen3 REQUIRED NO_MODULE)
find_path(OPENCV_INCLUDE_DIR opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(lib core imgproc imgcodecs)
  find_library(OPENCV_${lib}_LIBRARY opencv_${lib} REQUIRED)
endforeach()
find_package(Protobuf REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)
find_path(CPPZMQ_INCLUDE_DIR zmq.hpp REQUIRED)

add_library(aeroact_sampler STATIC sampler/src/flow.cpp sampler/src/mixture.cpp)
target_include_directories(aeroact_sampler PUBLIC sampler/include)
target_link_libraries(aeroact_sampler PUBLIC Eigen3::Eigen PRIVATE aeroact_warnings)

add_library(aeroact_observation STATIC observation/src/history.cpp observation/src/decode.cpp observation/src/pixels.cpp)
target_include_directories(aeroact_observation PUBLIC observation/include)
target_include_directories(aeroact_observation SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_link_libraries(aeroact_observation PUBLIC Eigen3::Eigen
  PRIVATE ${OPENCV_imgcodecs_LIBRARY} ${OPENCV_imgproc_LIBRARY} ${OPENCV_core_LIBRARY} aeroact_log aeroact_warnings)

add_library(aeroact_model STATIC model/src/model.cpp model/src/builtin.cpp model/src/registry.cpp)
target_include_directories(aeroact_model PUBLIC model/include)
target_link_libraries(aeroact_model PUBLIC aeroact_sampler aeroact_observation aeroact_trajectory PRIVATE aeroact_warnings)

# Worker protocol: C++ code generated into the build tree, used by client.cpp only.
set(AEROACT_WORKER_PROTO ${CMAKE_CURRENT_SOURCE_DIR}/worker/proto/aeroact_worker.proto)
set(AEROACT_WORKER_GEN ${CMAKE_BINARY_DIR}/generated/worker)
file(MAKE_DIRECTORY ${AEROACT_WORKER_GEN})
add_custom_command(
  OUTPUT ${AEROACT_WORKER_GEN}/aeroact_worker.pb.cc ${AEROACT_WORKER_GEN}/aeroact_worker.pb.h
  COMMAND protobuf::protoc --cpp_out=${AEROACT_WORKER_GEN} -I ${CMAKE_CURRENT_SOURCE_DIR}/worker/proto ${AEROACT_WORKER_PROTO}
  DEPENDS ${AEROACT_WORKER_PROTO}
  COMMENT "Generating the worker protocol (C++)")
add_library(aeroact_worker_client STATIC worker/src/client.cpp ${AEROACT_WORKER_GEN}/aeroact_worker.pb.cc)
target_include_directories(aeroact_worker_client PUBLIC worker/include PRIVATE ${AEROACT_WORKER_GEN} ${CPPZMQ_INCLUDE_DIR})
target_link_libraries(aeroact_worker_client PUBLIC aeroact_model PRIVATE protobuf::libprotobuf PkgConfig::ZMQ)
target_compile_options(aeroact_worker_client PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra>)

# The Python worker package, with its generated protocol module, in build/python (PYTHONPATH).
# It runs on Debian's interpreter (its numpy, zmq and protobuf are Debian packages), not on
# whatever python3 comes first in PATH (pyenv, conda).
find_program(AEROACT_WORKER_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT AEROACT_WORKER_PYTHON)
  set(AEROACT_WORKER_PYTHON ${Python3_EXECUTABLE})
endif()
set(AEROACT_WORKER_PYTHON ${AEROACT_WORKER_PYTHON} PARENT_SCOPE)
set(AEROACT_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
file(GLOB AEROACT_WORKER_PY CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/worker/python/aeroact_worker/*.py)
set(AEROACT_WORKER_PY_OUT)
foreach(py ${AEROACT_WORKER_PY})
  get_filename_component(name ${py} NAME)
  list(APPEND AEROACT_WORKER_PY_OUT ${AEROACT_PYTHON_DIR}/aeroact_worker/${name})
  add_custom_command(OUTPUT ${AEROACT_PYTHON_DIR}/aeroact_worker/${name}
    COMMAND ${CMAKE_COMMAND} -E copy ${py} ${AEROACT_PYTHON_DIR}/aeroact_worker/${name} DEPENDS ${py})
endforeach()
add_custom_command(
  OUTPUT ${AEROACT_PYTHON_DIR}/aeroact_worker/aeroact_worker_pb2.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${AEROACT_PYTHON_DIR}/aeroact_worker
  COMMAND protobuf::protoc --python_out=${AEROACT_PYTHON_DIR}/aeroact_worker -I ${CMAKE_CURRENT_SOURCE_DIR}/worker/proto
          ${AEROACT_WORKER_PROTO}
  DEPENDS ${AEROACT_WORKER_PROTO}
  COMMENT "Generating the worker protocol (Python)")
add_custom_target(aeroact_worker_python ALL DEPENDS ${AEROACT_WORKER_PY_OUT} ${AEROACT_PYTHON_DIR}/aeroact_worker/aeroact_worker_pb2.py)

add_library(aeroact_inference STATIC inference/src/engine.cpp inference/src/execution.cpp)
target_include_directories(aeroact_inference PUBLIC inference/include)
target_link_libraries(aeroact_inference PUBLIC aeroact_model aeroact_time aeroact_trajectory_config PRIVATE aeroact_config aeroact_log aeroact_warnings)

add_library(aeroact_inference_node STATIC inference/src/node.cpp)
target_link_libraries(aeroact_inference_node PUBLIC aeroact_inference aeroact_transport aeroact_topics aeroact_messages
  PRIVATE aeroact_config aeroact_log aeroact_warnings)

# The service as a process (the runner, the model registry's production kinds), and its
# production program: no simulator code (tests/offboard checks it with ldd and nm).
add_library(aeroact_inference_service STATIC inference/src/service.cpp)
target_link_libraries(aeroact_inference_service PUBLIC aeroact_inference_node aeroact_cli
  PRIVATE aeroact_runner aeroact_worker_client aeroact_learned aeroact_learned_settings aeroact_config aeroact_warnings)
add_executable(aeroact-inference inference/src/inference_main.cpp)
target_link_libraries(aeroact-inference PRIVATE aeroact_inference_service aeroact_warnings)

# The privileged SITL expert (knows the simulator's episode; plans with OMPL). OMPL's headers
# stay in planner.cpp.
# Debian's omplConfig.cmake also lists Boost libraries libompl-dev does not install; libompl.so
# carries its own dependencies, so it is found directly.
find_path(OMPL_INCLUDE_DIR ompl/geometric/SimpleSetup.h PATH_SUFFIXES ompl-1.5 REQUIRED)
find_library(OMPL_LIBRARY ompl REQUIRED)
add_library(aeroact_expert STATIC expert/src/expert.cpp expert/src/planner.cpp)
target_include_directories(aeroact_expert PUBLIC expert/include)
target_include_directories(aeroact_expert SYSTEM PRIVATE ${OMPL_INCLUDE_DIR})
target_link_libraries(aeroact_expert PUBLIC aeroact_model aeroact_world PRIVATE aeroact_trajectory_config aeroact_config ${OMPL_LIBRARY} aeroact_warnings)
# The SITL variant of the service: the production models plus the expert, fed by its own
# subscription to the simulator's status.
add_library(aeroact_expert_sitl STATIC expert/src/sitl_models.cpp)
target_include_directories(aeroact_expert_sitl PUBLIC expert/include)
target_link_libraries(aeroact_expert_sitl PUBLIC aeroact_model PRIVATE aeroact_expert aeroact_transport aeroact_topics aeroact_messages
  aeroact_config aeroact_warnings)
add_executable(aeroact-inference-sitl expert/src/inference_sitl_main.cpp)
target_link_libraries(aeroact-inference-sitl PRIVATE aeroact_inference_service aeroact_expert_sitl aeroact_warnings)

# The learned policy: its inputs from an observation (no libtorch), and the TorchScript module
# on Debian's libtorch (whose headers stay in learned_model.cpp). The Python package
# (aeroact_learned: model, dataset reader, trainer, export, worker model) is copied to
# build/python next to aeroact_worker; build/bin/aeroact-train runs the trainer on Debian's
# interpreter.
find_package(Torch REQUIRED)
add_library(aeroact_learned_features STATIC learned/src/features.cpp)
target_include_directories(aeroact_learned_features PUBLIC learned/include)
target_link_libraries(aeroact_learned_features PUBLIC aeroact_observation PRIVATE aeroact_trajectory aeroact_warnings)
add_library(aeroact_learned STATIC learned/src/learned_model.cpp)
target_link_libraries(aeroact_learned PUBLIC aeroact_model aeroact_learned_features PRIVATE torch aeroact_warnings)
# Its settings from the config (inference.model.learned, inference.history): the service and the
# tools that load a model read them through one function.
add_library(aeroact_learned_settings STATIC learned/src/settings.cpp)
target_link_libraries(aeroact_learned_settings PUBLIC aeroact_model aeroact_learned_features aeroact_config
  PRIVATE aeroact_inference aeroact_warnings)
file(GLOB AEROACT_LEARNED_PY CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/learned/python/aeroact_learned/*.py)
set(AEROACT_LEARNED_PY_OUT)
foreach(py ${AEROACT_LEARNED_PY})
  get_filename_component(name ${py} NAME)
  list(APPEND AEROACT_LEARNED_PY_OUT ${AEROACT_PYTHON_DIR}/aeroact_learned/${name})
  add_custom_command(OUTPUT ${AEROACT_PYTHON_DIR}/aeroact_learned/${name}
    COMMAND ${CMAKE_COMMAND} -E copy ${py} ${AEROACT_PYTHON_DIR}/aeroact_learned/${name} DEPENDS ${py})
endforeach()
add_custom_target(aeroact_learned_python ALL DEPENDS ${AEROACT_LEARNED_PY_OUT})
file(WRITE ${CMAKE_BINARY_DIR}/bin/aeroact-train
  "#!/bin/sh\n# The trainer (offboard/learned/python/aeroact_learned/train.py) on Debian's interpreter.\n"
  "PYTHONPATH=\"${AEROACT_PYTHON_DIR}\${PYTHONPATH:+:\$PYTHONPATH}\" exec ${AEROACT_WORKER_PYTHON} -m aeroact_learned.train \"\$@\"\n")
file(CHMOD ${CMAKE_BINARY_DIR}/bin/aeroact-train PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
