# Cross-compiling for the onboard computer (arm64, a Radxa-class board) on a Debian 12 amd64 host
# with crossbuild-essential-arm64 and the multiarch :arm64 -dev packages (deploy/arm64/build.sh).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# GCC's note that aarch64 passed some pairs differently before GCC 10.1: nothing of ours mixes
# code from compilers that old.
set(CMAKE_CXX_FLAGS_INIT -Wno-psabi)
# Multiarch: the arm64 libraries and their CMake packages live in /usr/lib/aarch64-linux-gnu,
# the headers are the host's (/usr/include, the same version: Multi-Arch: same).
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)  # fastddsgen, python3: the host's
# Tests and gtest's discovery run the arm64 binaries under qemu-user (the libraries and the
# loader are where multiarch put them, under /).
find_program(AEROACT_QEMU qemu-aarch64-static REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${AEROACT_QEMU} -L /)
set(PKG_CONFIG_EXECUTABLE aarch64-linux-gnu-pkg-config CACHE FILEPATH "")
set(yaml-cpp_DIR ${CMAKE_CURRENT_LIST_DIR}/yaml-cpp CACHE PATH "")
