# Fuzz targets: fuzz_<name>.cpp each define LLVMFuzzerTestOneInput over one decoder.
#   default build (g++, CI): fuzz_<name>_replay = the target + replay_main.cpp, run by ctest over
#     corpus/<name>/ and 20000 deterministic mutations of it (FuzzCorpus.<name>);
#   AEROACT_FUZZ=ON (clang, tests/fuzz/run.sh): fuzz_<name> libFuzzer binaries with ASan + UBSan.
option(AEROACT_FUZZ "build libFuzzer targets (clang: CMAKE_CXX_FLAGS with -fsanitize=fuzzer-no-link)" OFF)
set(fuzz_libs_cdr aeroact_transport aeroact_messages)
set(fuzz_libs_chunk aeroact_tracker_node aeroact_tracker aeroact_transport aeroact_messages aeroact_config aeroact_time)
set(fuzz_libs_mcap aeroact_recording)
set(fuzz_libs_worker aeroact_worker_client)
foreach(name cdr chunk mcap worker)
  if(AEROACT_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${name} PRIVATE ${fuzz_libs_${name}})
  else()
    add_executable(fuzz_${name}_replay fuzz_${name}.cpp replay_main.cpp)
    target_link_libraries(fuzz_${name}_replay PRIVATE ${fuzz_libs_${name}} aeroact_warnings)
    add_test(NAME FuzzCorpus.${name} COMMAND fuzz_${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} 20000)
    set_tests_properties(FuzzCorpus.${name} PROPERTIES TIMEOUT 300)
  endif()
endforeach()
