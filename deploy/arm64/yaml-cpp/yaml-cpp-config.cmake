# yaml-cpp for the arm64 cross-build. Debian's libyaml-cpp-dev is not Multi-Arch: same (its
# :arm64 package cannot be installed beside the host's), so the headers are the host's (the same
# version) and the library is the one of the arm64 runtime package, libyaml-cpp0.7:arm64.
if(NOT TARGET yaml-cpp)
  find_library(AEROACT_YAML_CPP_ARM64 NAMES libyaml-cpp.so.0.7 PATHS /usr/lib/aarch64-linux-gnu NO_DEFAULT_PATH
    REQUIRED)
  add_library(yaml-cpp SHARED IMPORTED)
  set_target_properties(yaml-cpp PROPERTIES IMPORTED_LOCATION ${AEROACT_YAML_CPP_ARM64}
    INTERFACE_INCLUDE_DIRECTORIES /usr/include)
endif()
set(yaml-cpp_FOUND TRUE)
