# Cross-compiles usvt for 64-bit ARM Linux (the boat's Jetson AGX Xavier) against a target root file system.
#   cmake -S . -B build-aarch64 -G Ninja -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake \
#         -DUSVT_SYSROOT=/path/to/arm64/rootfs
# USVT_SYSROOT (cache variable or environment variable) is a root file system of the target with the -dev packages
# of deploy/install-deps installed; deploy/cross/build-aarch64 makes one from Debian with debootstrap.
# Compilers: Debian's g++-aarch64-linux-gnu by default; set USVT_CROSS_PREFIX for another triplet or a full path
# prefix (e.g. an L4T toolchain's bin/aarch64-buildroot-linux-gnu-).
# Code generators run on the build host: idlc is searched outside the sysroot (CycloneDDS's idlc_generate does so
# when cross-compiling), so the host's cyclonedds-tools must be the same Cyclone version as the target's libddsc.
# Test executables run under qemu-user (CMAKE_CROSSCOMPILING_EMULATOR), so ctest and Catch2's test discovery work
# on the build host.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

if(NOT USVT_SYSROOT AND DEFINED ENV{USVT_SYSROOT})
  set(USVT_SYSROOT "$ENV{USVT_SYSROOT}")
endif()
if(NOT USVT_SYSROOT OR NOT EXISTS "${USVT_SYSROOT}/usr/include")
  message(FATAL_ERROR "aarch64 toolchain: set USVT_SYSROOT to the target's root file system (got '${USVT_SYSROOT}')")
endif()
set(USVT_SYSROOT "${USVT_SYSROOT}" CACHE PATH "Root file system of the aarch64 target")
# try_compile projects re-read this file: hand them the sysroot and the compiler prefix.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES USVT_SYSROOT USVT_CROSS_PREFIX)

if(NOT USVT_CROSS_PREFIX)
  set(USVT_CROSS_PREFIX "aarch64-linux-gnu-")
endif()
set(CMAKE_C_COMPILER "${USVT_CROSS_PREFIX}gcc")
set(CMAKE_CXX_COMPILER "${USVT_CROSS_PREFIX}g++")

set(CMAKE_SYSROOT "${USVT_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH "${USVT_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)  # tools (idlc, python3, pkg-config) come from the host
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config (libsystemd): the host's pkg-config reading the target's .pc files.
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${USVT_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR}
    "${USVT_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${USVT_SYSROOT}/usr/lib/pkgconfig:${USVT_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# Run target executables (tests, Catch2's test listing) with qemu-user and the target's dynamic loader.
find_program(USVT_QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64 NO_CMAKE_FIND_ROOT_PATH)
if(USVT_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${USVT_QEMU_AARCH64};-L;${USVT_SYSROOT}")
endif()
