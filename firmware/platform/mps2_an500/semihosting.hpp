// Arm semihosting (the debugger's, here QEMU's, console and exit): BKPT 0xAB on M-profile.
#pragma once
#include <cstdint>

namespace cvs::fw::semihosting {

enum : std::uint32_t { kWrite0 = 0x04, kExit = 0x18, kExitExtended = 0x20 };
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

inline std::uint32_t call(std::uint32_t op, const void* arg) noexcept {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

/// Write a NUL-terminated string to the host console.
inline void write0(const char* s) noexcept { call(kWrite0, s); }

/// Stop the program; QEMU exits with `status`.
[[noreturn]] inline void exit(int status) noexcept {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(status)};
  call(kExitExtended, block);
  for (;;) call(kExit, reinterpret_cast<const void*>(kAdpStoppedApplicationExit));  // older hosts
}

}  // namespace cvs::fw::semihosting
