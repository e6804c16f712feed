# Cross toolchain: bare-metal Arm Cortex-M7 with the double-precision FPU (FPv5-D16), hard-float
# ABI, Debian's gcc-arm-none-eabi + newlib(-nano) + libstdc++-arm-none-eabi-newlib.
#
#   cmake --preset cortex-m7            (see CMakePresets.json)
#   cmake -S . -B build-m7 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/arm-none-eabi-cortex-m7.cmake
#
# Code generation is the one an OpenMV H7-class board wants: Thumb-2, no exceptions, no RTTI, no
# thread-safe statics (no RTOS), sections per function/object so that --gc-sections drops what the
# firmware does not call, and no fused multiply-adds (-ffp-contract=off) so that the results are
# bit-identical to the x86-64 and aarch64 builds.
#
# Executables run under QEMU's mps2-an500 machine (a Cortex-M7 board model) with semihosting for
# their output and exit code, and with -icount shift=0 so that the SysTick timer counts
# instructions (25 MHz SysTick = 1 tick per 40 instructions): ctest uses the emulator below.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CVS_CROSS_PREFIX arm-none-eabi- CACHE STRING "Prefix of the cross tools")
set(CMAKE_C_COMPILER ${CVS_CROSS_PREFIX}gcc)
set(CMAKE_CXX_COMPILER ${CVS_CROSS_PREFIX}g++)
set(CMAKE_ASM_COMPILER ${CVS_CROSS_PREFIX}gcc)
set(CMAKE_AR ${CVS_CROSS_PREFIX}ar CACHE FILEPATH "")
set(CMAKE_RANLIB ${CVS_CROSS_PREFIX}ranlib CACHE FILEPATH "")
set(CMAKE_OBJCOPY ${CVS_CROSS_PREFIX}objcopy CACHE FILEPATH "")
set(CMAKE_SIZE ${CVS_CROSS_PREFIX}size CACHE FILEPATH "")

# No OS to link a test executable against during compiler checks.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(CVS_CPU_FLAGS "-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb")
set(CVS_CODEGEN_FLAGS "-ffunction-sections -fdata-sections -ffp-contract=off")
set(CMAKE_C_FLAGS_INIT "${CVS_CPU_FLAGS} ${CVS_CODEGEN_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT
    "${CVS_CPU_FLAGS} ${CVS_CODEGEN_FLAGS} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${CVS_CPU_FLAGS}")
# newlib-nano; the firmware provides its own startup code, syscalls and a trapping allocator.
set(CMAKE_EXE_LINKER_FLAGS_INIT "${CVS_CPU_FLAGS} --specs=nano.specs -nostartfiles -Wl,--gc-sections")

# Position-independent code means nothing on a bare-metal image.
set(CMAKE_POSITION_INDEPENDENT_CODE OFF)

set(CMAKE_FIND_ROOT_PATH /usr/lib/arm-none-eabi)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# ctest runs every executable target under QEMU; the ELF is passed after -kernel.
find_program(CVS_QEMU_SYSTEM_ARM qemu-system-arm)
if(CVS_QEMU_SYSTEM_ARM)
  set(CMAKE_CROSSCOMPILING_EMULATOR
      ${CVS_QEMU_SYSTEM_ARM} -M mps2-an500 -cpu cortex-m7 -display none -monitor none -serial none
      -semihosting-config enable=on,target=native -icount shift=0 -kernel)
endif()

set(CVS_EMBEDDED_PLATFORM mps2-an500 CACHE STRING "Board support the embedded test firmware links against")
