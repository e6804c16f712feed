# Cross toolchain: 64-bit Arm Linux (Raspberry Pi 4/5, Jetson, i.MX8-class boards), Debian's
# g++-aarch64-linux-gnu. The portable core only (OpenCV off); executables run under qemu-user.
#
#   cmake --preset aarch64              (see CMakePresets.json)
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CVS_CROSS_PREFIX aarch64-linux-gnu- CACHE STRING "Prefix of the cross tools")
set(CMAKE_C_COMPILER ${CVS_CROSS_PREFIX}gcc)
set(CMAKE_CXX_COMPILER ${CVS_CROSS_PREFIX}g++)

# Same floating-point contract as the other targets: no fused multiply-adds.
set(CMAKE_C_FLAGS_INIT "-ffp-contract=off")
set(CMAKE_CXX_FLAGS_INIT "-ffp-contract=off")

set(CVS_AARCH64_SYSROOT /usr/aarch64-linux-gnu CACHE PATH "Target libraries (Debian's cross libc)")
set(CMAKE_FIND_ROOT_PATH ${CVS_AARCH64_SYSROOT})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

find_program(CVS_QEMU_AARCH64 qemu-aarch64)
if(CVS_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${CVS_QEMU_AARCH64} -L ${CVS_AARCH64_SYSROOT})
endif()

set(CVS_EMBEDDED_PLATFORM hosted CACHE STRING "Board support the embedded test firmware links against")
