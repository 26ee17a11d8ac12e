include(GoogleTest)

# Each test case runs as its own ctest test (so they run in parallel) and picks its own DDS
# domain id from tests/support/dds.hpp, so parallel tests never hear each other.

# The helpers every test links (with gtest's main): DDS domains and loopback nodes, temporary
# folders removed after a passing run, the simulator's hand-built episodes, the official MCAP
# reader's bridge. Included as "support/<name>.hpp".
add_library(aeroact_test_support STATIC support/src/test_files.cpp)
target_include_directories(aeroact_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aeroact_test_support PUBLIC GTest::gtest_main PRIVATE aeroact_warnings)

# The onboard computer's unit tests first: with AEROACT_ONBOARD_ONLY (the arm64 cross-build,
# deploy/arm64/build.sh) they are all there is, run under qemu-user.
add_executable(config_tests config/config_test.cpp)
target_link_libraries(config_tests PRIVATE aeroact_config aeroact_control_config aeroact_transport aeroact_time aeroact_test_support aeroact_warnings)
gtest_discover_tests(config_tests DISCOVERY_TIMEOUT 60)

add_executable(trajectory_tests trajectory/quintic_frames_test.cpp trajectory/chunk_test.cpp
  trajectory/flatness_validity_test.cpp)
target_link_libraries(trajectory_tests PRIVATE aeroact_trajectory_config aeroact_trajectory aeroact_config aeroact_test_support aeroact_warnings)
gtest_discover_tests(trajectory_tests DISCOVERY_TIMEOUT 60)

add_executable(estimation_tests estimation/estimator_test.cpp)
target_link_libraries(estimation_tests PRIVATE aeroact_estimation aeroact_sim aeroact_config aeroact_test_support
  aeroact_warnings)
target_compile_definitions(estimation_tests PRIVATE AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(estimation_tests DISCOVERY_TIMEOUT 60)

add_executable(safety_tests safety/safety_test.cpp)
target_link_libraries(safety_tests PRIVATE aeroact_safety aeroact_sim aeroact_config aeroact_test_support aeroact_warnings)
gtest_discover_tests(safety_tests DISCOVERY_TIMEOUT 60)

# One of them freezes a CPU on purpose for 0.15 s: alone (RUN_SERIAL), not under a neighbour's timing.
add_executable(host_tests host/cpu_witness_test.cpp)
target_link_libraries(host_tests PRIVATE aeroact_host aeroact_warnings GTest::gtest_main)
gtest_discover_tests(host_tests DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)

add_executable(tracker_tests tracker/handoff_test.cpp tracker/closed_loop_test.cpp)
target_link_libraries(tracker_tests PRIVATE aeroact_tracker aeroact_sim_tracking aeroact_config aeroact_test_support aeroact_warnings)
gtest_discover_tests(tracker_tests DISCOVERY_TIMEOUT 60)

add_executable(clocksync_tests clocksync/offset_estimator_test.cpp)
target_link_libraries(clocksync_tests PRIVATE aeroact_clocksync aeroact_test_support aeroact_warnings)
gtest_discover_tests(clocksync_tests DISCOVERY_TIMEOUT 60)

add_executable(mocap_tests mocap/natnet_codec_test.cpp mocap/server_clock_axes_test.cpp mocap/vrpn_codec_test.cpp)
target_link_libraries(mocap_tests PRIVATE aeroact_mocap aeroact_mocap_node aeroact_test_support aeroact_warnings)
target_compile_definitions(mocap_tests PRIVATE AEROACT_NATNET_DATA="${CMAKE_CURRENT_SOURCE_DIR}/mocap/data/natnet-v3/test_data")
gtest_discover_tests(mocap_tests DISCOVERY_TIMEOUT 60)

add_executable(fc_tests fc/msp_test.cpp fc/crsf_test.cpp fc/px4_test.cpp)
target_link_libraries(fc_tests PRIVATE aeroact_fc aeroact_px4_messages aeroact_transport aeroact_time
  aeroact_test_support aeroact_warnings)
gtest_discover_tests(fc_tests DISCOVERY_TIMEOUT 60)

if(AEROACT_ONBOARD_ONLY)
  return()
endif()

add_executable(transport_tests
  transport/cdr_test.cpp
  transport/naming_test.cpp
  transport/loopback_test.cpp
  transport/faults_test.cpp
  transport/interop_process_test.cpp
  transport/node_clock_test.cpp
  transport/topic_table_test.cpp)
target_link_libraries(transport_tests PRIVATE aeroact_transport aeroact_topics aeroact_dds_exchange aeroact_messages_testing
  aeroact_process aeroact_config aeroact_test_support aeroact_warnings)
target_compile_definitions(transport_tests PRIVATE AEROACT_DDS_PEER="$<TARGET_FILE:aeroact-dds-peer>"
  AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(transport_tests aeroact-dds-peer)
gtest_discover_tests(transport_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180)

add_executable(chunk_cli_tests trajectory/chunk_cli_test.cpp)
target_link_libraries(chunk_cli_tests PRIVATE aeroact_trajectory_config aeroact_chunk_tool aeroact_config aeroact_process aeroact_test_support
  aeroact_warnings)
target_compile_definitions(chunk_cli_tests PRIVATE AEROACT_CHUNK_CLI="$<TARGET_FILE:aeroact-chunk>")
add_dependencies(chunk_cli_tests aeroact-chunk)
gtest_discover_tests(chunk_cli_tests DISCOVERY_TIMEOUT 60)

add_executable(sim_tests sim/dynamics_test.cpp sim/flight_controller_test.cpp sim/sensors_test.cpp
  sim/contact_metrics_test.cpp sim/renderer_test.cpp sim/scenario_batch_test.cpp)
target_link_libraries(sim_tests PRIVATE aeroact_sim aeroact_sim_render aeroact_config aeroact_test_support aeroact_warnings)
target_compile_definitions(sim_tests PRIVATE AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  AEROACT_PYTHON_EXE="${AEROACT_WORKER_PYTHON}")
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60)

add_executable(sim_process_tests sim/sim_process_test.cpp)
target_link_libraries(sim_process_tests PRIVATE aeroact_sim_node aeroact_process aeroact_config aeroact_test_support
  aeroact_warnings)
target_compile_definitions(sim_process_tests PRIVATE AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  AEROACT_SIM_BIN="$<TARGET_FILE:aeroact-sim>" AEROACT_PILOT_BIN="$<TARGET_FILE:aeroact-sim-pilot>")
add_dependencies(sim_process_tests aeroact-sim aeroact-sim-pilot)
gtest_discover_tests(sim_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180)

add_executable(estimation_process_tests estimation/estimator_process_test.cpp)
target_link_libraries(estimation_process_tests PRIVATE aeroact_transport aeroact_messages aeroact_time aeroact_process
  aeroact_test_support aeroact_warnings)
target_compile_definitions(estimation_process_tests PRIVATE AEROACT_SIM_BIN="$<TARGET_FILE:aeroact-sim>"
  AEROACT_ESTIMATOR_BIN="$<TARGET_FILE:aeroact-estimator>")
add_dependencies(estimation_process_tests aeroact-sim aeroact-estimator)
gtest_discover_tests(estimation_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

add_executable(safety_process_tests safety/safety_process_test.cpp)
target_link_libraries(safety_process_tests PRIVATE aeroact_transport aeroact_process aeroact_test_support aeroact_warnings)
target_compile_definitions(safety_process_tests PRIVATE AEROACT_SIM_BIN="$<TARGET_FILE:aeroact-sim>"
  AEROACT_ESTIMATOR_BIN="$<TARGET_FILE:aeroact-estimator>" AEROACT_SAFETY_BIN="$<TARGET_FILE:aeroact-safety>"
  AEROACT_OPERATOR_BIN="$<TARGET_FILE:aeroact-operator>")
add_dependencies(safety_process_tests aeroact-sim aeroact-estimator aeroact-safety aeroact-operator)
gtest_discover_tests(safety_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180)

find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
add_executable(control_tests control/mpc_test.cpp)
target_link_libraries(control_tests PRIVATE aeroact_trajectory_config aeroact_control_config aeroact_control aeroact_sim aeroact_config PkgConfig::IPOPT aeroact_test_support
  aeroact_warnings)
gtest_discover_tests(control_tests DISCOVERY_TIMEOUT 60)

add_executable(tracker_process_tests tracker/tracker_process_test.cpp)
target_link_libraries(tracker_process_tests PRIVATE aeroact_transport aeroact_process aeroact_trajectory aeroact_time
  aeroact_test_support aeroact_warnings)
target_compile_definitions(tracker_process_tests PRIVATE AEROACT_SIM_BIN="$<TARGET_FILE:aeroact-sim>"
  AEROACT_ESTIMATOR_BIN="$<TARGET_FILE:aeroact-estimator>" AEROACT_SAFETY_BIN="$<TARGET_FILE:aeroact-safety>"
  AEROACT_OPERATOR_BIN="$<TARGET_FILE:aeroact-operator>" AEROACT_TRACKER_BIN="$<TARGET_FILE:aeroact-tracker>")
add_dependencies(tracker_process_tests aeroact-sim aeroact-estimator aeroact-safety aeroact-operator aeroact-tracker)
gtest_discover_tests(tracker_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180)

# Offboard: sampler, observation history, model workers, the inference service.
set(AEROACT_TEST_OPENCV ${OPENCV_imgcodecs_LIBRARY} ${OPENCV_imgproc_LIBRARY} ${OPENCV_core_LIBRARY})
add_executable(offboard_tests offboard/sampler_test.cpp offboard/history_test.cpp)
target_include_directories(offboard_tests SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_link_libraries(offboard_tests PRIVATE aeroact_sampler aeroact_observation ${AEROACT_TEST_OPENCV}
  aeroact_test_support aeroact_warnings)
gtest_discover_tests(offboard_tests DISCOVERY_TIMEOUT 60)

add_executable(model_registry_tests offboard/model_registry_test.cpp)
target_link_libraries(model_registry_tests PRIVATE aeroact_model aeroact_config aeroact_test_support aeroact_warnings)
gtest_discover_tests(model_registry_tests DISCOVERY_TIMEOUT 60)

# The production service carries no simulator code: no OMPL linked, no sim/world/expert symbol
# (the SITL variant has the expert's, so the check is seen to find them).
add_test(NAME InferenceBinaries.ProductionCarriesNoSitlCode
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/offboard/production_binary_test.sh $<TARGET_FILE:aeroact-inference>
          $<TARGET_FILE:aeroact-inference-sitl>)

add_executable(execution_tests offboard/execution_test.cpp)
target_link_libraries(execution_tests PRIVATE aeroact_inference aeroact_config aeroact_test_support aeroact_warnings)
gtest_discover_tests(execution_tests DISCOVERY_TIMEOUT 60)

add_executable(worker_tests offboard/worker_test.cpp)
target_link_libraries(worker_tests PRIVATE aeroact_worker_client aeroact_model aeroact_process aeroact_test_support
  aeroact_warnings)
target_compile_definitions(worker_tests PRIVATE AEROACT_PYTHON_DIR="${CMAKE_BINARY_DIR}/python"
  AEROACT_PYTHON_EXE="${AEROACT_WORKER_PYTHON}")
add_dependencies(worker_tests aeroact_worker_python)
gtest_discover_tests(worker_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

add_executable(inference_process_tests offboard/inference_process_test.cpp)
target_include_directories(inference_process_tests SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_link_libraries(inference_process_tests PRIVATE aeroact_trajectory_config aeroact_transport aeroact_messages aeroact_process
  aeroact_model aeroact_trajectory aeroact_time ${AEROACT_TEST_OPENCV} aeroact_test_support aeroact_warnings)
target_compile_definitions(inference_process_tests PRIVATE AEROACT_INFERENCE_BIN="$<TARGET_FILE:aeroact-inference>"
  AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  AEROACT_PYTHON_DIR="${CMAKE_BINARY_DIR}/python" AEROACT_PYTHON_EXE="${AEROACT_WORKER_PYTHON}")
add_dependencies(inference_process_tests aeroact-inference aeroact_worker_python)
gtest_discover_tests(inference_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180)

# The full mission: the expert, and the distributed stack flying it.
add_executable(expert_tests mission/expert_test.cpp)
target_link_libraries(expert_tests PRIVATE aeroact_expert aeroact_sim aeroact_config aeroact_trajectory aeroact_test_support
  aeroact_warnings)
target_compile_definitions(expert_tests PRIVATE AEROACT_SCENARIOS="${CMAKE_SOURCE_DIR}/deploy/scenarios")
gtest_discover_tests(expert_tests DISCOVERY_TIMEOUT 60)

add_executable(mission_process_tests mission/mission_process_test.cpp)
find_package(Eigen3 REQUIRED NO_MODULE)
target_link_libraries(mission_process_tests PRIVATE aeroact_launch aeroact_process aeroact_transport aeroact_recording aeroact_time aeroact_topics
  aeroact_test_support Eigen3::Eigen aeroact_warnings)
target_compile_definitions(mission_process_tests PRIVATE AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  AEROACT_BUILD_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(mission_process_tests aeroact-sim aeroact-estimator aeroact-safety aeroact-tracker aeroact-inference-sitl
  aeroact-operator aeroact-record aeroact-mcap-info aeroact-latency aeroact-clocksync aeroact-natnet-server
  aeroact-mocap-natnet)
if(TARGET aeroact-link-impair)
  add_dependencies(mission_process_tests aeroact-link-impair)
endif()
# A whole stack (twelve processes) beside other process tests on two cores would judge the
# machine, not the stack (the simulator falls behind real time): alone, as the fault matrix.
gtest_discover_tests(mission_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 200 RUN_SERIAL TRUE)

add_executable(launch_tests launch/launcher_test.cpp launch/onboard_launch_test.cpp)
target_link_libraries(launch_tests PRIVATE aeroact_launch aeroact_process aeroact_test_support aeroact_warnings)
target_compile_definitions(launch_tests PRIVATE AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}" AEROACT_BUILD_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(launch_tests aeroact-mocap-natnet aeroact-mocap-vrpn aeroact-fc-msp aeroact-fc-px4 aeroact-estimator aeroact-safety
  aeroact-tracker aeroact-clocksync)
gtest_discover_tests(launch_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

add_executable(mission_eval_tests mission/eval_test.cpp)
target_link_libraries(mission_eval_tests PRIVATE aeroact_mission_eval aeroact_model aeroact_inference aeroact_world aeroact_process
  aeroact_config aeroact_test_support aeroact_warnings)
target_compile_definitions(mission_eval_tests PRIVATE AEROACT_SCENARIOS="${CMAKE_SOURCE_DIR}/deploy/scenarios"
  AEROACT_EVAL_BIN="$<TARGET_FILE:aeroact-mission-eval>")
add_dependencies(mission_eval_tests aeroact-mission-eval)
gtest_discover_tests(mission_eval_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

add_executable(clocksync_process_tests clocksync/clocksync_process_test.cpp)
target_link_libraries(clocksync_process_tests PRIVATE aeroact_clocksync_node aeroact_process aeroact_transport
  aeroact_test_support aeroact_warnings)
target_compile_definitions(clocksync_process_tests PRIVATE AEROACT_CLOCKSYNC_BIN="$<TARGET_FILE:aeroact-clocksync>")
add_dependencies(clocksync_process_tests aeroact-clocksync)
gtest_discover_tests(clocksync_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# Recording: our MCAP files against the official reader (Node.js + tests/mcap, see .ci/run).
add_executable(recording_tests recording/mcap_test.cpp)
target_link_libraries(recording_tests PRIVATE aeroact_recording aeroact_config aeroact_test_support aeroact_warnings)
target_compile_definitions(recording_tests PRIVATE AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(recording_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

add_executable(record_replay_process_tests recording/record_replay_test.cpp)
target_link_libraries(record_replay_process_tests PRIVATE aeroact_recording aeroact_process aeroact_transport
  aeroact_time aeroact_test_support aeroact_warnings)
target_compile_definitions(record_replay_process_tests PRIVATE AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  AEROACT_RECORD_BIN="$<TARGET_FILE:aeroact-record>" AEROACT_REPLAY_BIN="$<TARGET_FILE:aeroact-replay>")
add_dependencies(record_replay_process_tests aeroact-record aeroact-replay)
gtest_discover_tests(record_replay_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

add_executable(latency_tests latency/latency_test.cpp)
target_link_libraries(latency_tests PRIVATE aeroact_latency aeroact_time aeroact_test_support aeroact_warnings)
gtest_discover_tests(latency_tests DISCOVERY_TIMEOUT 60)

# The fault matrix (tools/faults): its logic as a library, and each case as a SITL mission of
# the whole stack (aeroact-faults --case NAME; about 25 s each). The missions run one at a time
# (RUN_SERIAL): their failsafe timings are tenths of a second, not to be shared with a CPU-bound
# neighbour on a 2-core machine. Domains 170..189 (tests/support/dds.hpp).
add_executable(impair_tests impair/delay_line_test.cpp)
target_link_libraries(impair_tests PRIVATE aeroact_impair aeroact_test_support aeroact_warnings)
gtest_discover_tests(impair_tests DISCOVERY_TIMEOUT 60)

add_executable(faults_tests faults/faults_test.cpp)
target_link_libraries(faults_tests PRIVATE aeroact_trajectory_config aeroact_faults aeroact_tracker_node aeroact_config aeroact_time
  aeroact_test_support aeroact_warnings)
gtest_discover_tests(faults_tests DISCOVERY_TIMEOUT 60)
set(AEROACT_FAULT_CASES baseline inference_killed_restarted inference_killed inference_stopped tracker_killed
  tracker_stopped estimator_killed safety_killed mocap_dropout_0.2s mocap_dropout_1s mocap_lost hostile_chunks
  operator_misuse host_freeze cpu_freeze inference_crash_loop safety_killed_restarted)
set(domain 170)
foreach(case ${AEROACT_FAULT_CASES})
  add_test(NAME FaultMatrix.${case}
    COMMAND aeroact-faults --case ${case} --domain ${domain} --out ${CMAKE_BINARY_DIR}/faults
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(FaultMatrix.${case} PROPERTIES TIMEOUT 150 RUN_SERIAL TRUE)
  math(EXPR domain "${domain} + 1")
endforeach()

# DDS Security: a secured safety monitor process, a keystore made by deploy/security/make_keystore.sh.
add_executable(security_process_tests transport/security_process_test.cpp)
target_link_libraries(security_process_tests PRIVATE aeroact_transport aeroact_process aeroact_time aeroact_test_support
  aeroact_warnings)
target_compile_definitions(security_process_tests PRIVATE AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  AEROACT_SAFETY_BIN="$<TARGET_FILE:aeroact-safety>")
add_dependencies(security_process_tests aeroact-safety)
gtest_discover_tests(security_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
# The baseline mission secured: every process on Fast DDS with DDS Security (its own identity),
# the runner as an operator's identity.
add_test(NAME FaultMatrix.keystore
  COMMAND /bin/bash ${CMAKE_SOURCE_DIR}/deploy/security/make_keystore.sh ${CMAKE_BINARY_DIR}/faults/keystore)
set_tests_properties(FaultMatrix.keystore PROPERTIES FIXTURES_SETUP fault_keystore)
add_test(NAME FaultMatrix.secured_baseline
  COMMAND aeroact-faults --case baseline --keystore ${CMAKE_BINARY_DIR}/faults/keystore --domain 189
    --out ${CMAKE_BINARY_DIR}/faults/secured
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(FaultMatrix.secured_baseline PROPERTIES FIXTURES_REQUIRED fault_keystore RUN_SERIAL TRUE
  TIMEOUT 150)
add_subdirectory(fuzz)

# Motion capture: the NatNet codec against real Motive packets, the VRPN codec, the clock, stamp
# and axis mappings; the client processes against the fake Motive and VRPN servers over loopback.

add_executable(mocap_process_tests mocap/natnet_process_test.cpp mocap/vrpn_process_test.cpp)
target_link_libraries(mocap_process_tests PRIVATE aeroact_natnet_server aeroact_transport aeroact_messages aeroact_time
  aeroact_process aeroact_test_support aeroact_warnings)
target_compile_definitions(mocap_process_tests PRIVATE AEROACT_NATNET_CLIENT_BIN="$<TARGET_FILE:aeroact-mocap-natnet>"
  AEROACT_NATNET_SERVER_BIN="$<TARGET_FILE:aeroact-natnet-server>" AEROACT_VRPN_CLIENT_BIN="$<TARGET_FILE:aeroact-mocap-vrpn>"
  AEROACT_VRPN_SERVER_BIN="$<TARGET_FILE:aeroact-vrpn-server>")
add_dependencies(mocap_process_tests aeroact-mocap-natnet aeroact-natnet-server aeroact-mocap-vrpn aeroact-vrpn-server)
gtest_discover_tests(mocap_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# Flight-controller bridges: the MSP and CRSF codecs, thrust and rate maps, the command guard, PX4's frames,
# CDR layouts and topic names; the MSP bridge process over a pty and TCP to the fake Betaflight
# process; the PX4 bridge process over DDS to the fake PX4 (tests/fc/fake_px4.hpp).

add_executable(fc_process_tests fc/msp_bridge_process_test.cpp fc/px4_bridge_process_test.cpp fc/fake_px4.cpp)
target_link_libraries(fc_process_tests PRIVATE aeroact_fc aeroact_px4_messages aeroact_link aeroact_transport
  aeroact_messages aeroact_time aeroact_process aeroact_test_support aeroact_warnings)
target_compile_definitions(fc_process_tests PRIVATE AEROACT_FC_MSP_BIN="$<TARGET_FILE:aeroact-fc-msp>"
  AEROACT_FAKE_BETAFLIGHT_BIN="$<TARGET_FILE:aeroact-fake-betaflight>" AEROACT_FC_PX4_BIN="$<TARGET_FILE:aeroact-fc-px4>")
add_dependencies(fc_process_tests aeroact-fc-msp aeroact-fake-betaflight aeroact-fc-px4)
gtest_discover_tests(fc_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# The learned policy: the dataset (HDF5, read by h5py), labels from the flown trajectory, a short
# training run, the TorchScript module in C++ against the Python model.
add_executable(learned_tests learned/learned_test.cpp)
target_link_libraries(learned_tests PRIVATE aeroact_dataset aeroact_learned aeroact_process aeroact_config
  aeroact_trajectory_config aeroact_test_support aeroact_warnings)
target_compile_definitions(learned_tests PRIVATE AEROACT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  AEROACT_BUILD_DIR="${CMAKE_BINARY_DIR}" AEROACT_PYTHON_EXE="${AEROACT_WORKER_PYTHON}")
add_dependencies(learned_tests aeroact_learned_python aeroact_worker_python aeroact-dataset)
gtest_discover_tests(learned_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
