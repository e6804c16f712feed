// mps2-an500 platform: semihosting console, SysTick as an instruction counter, stack painting.
//
// Under QEMU with -icount shift=0 the virtual clock advances 1 ns per instruction, and the mps2
// SysTick runs from the 25 MHz system clock: one tick per 40 instructions, deterministic. On a
// real board the same counter gives core clock cycles (set CLKSOURCE to the processor clock).
#include <cstdint>

#include "cvs_fw/platform.hpp"
#include "semihosting.hpp"

extern "C" {
extern std::uint32_t __stack_bottom[], __stack_top[];
void SysTick_Handler();
}

namespace {

struct SysTickRegs {
  volatile std::uint32_t csr;  // control and status
  volatile std::uint32_t rvr;  // reload value
  volatile std::uint32_t cvr;  // current value (counts down)
  volatile std::uint32_t calib;
};
SysTickRegs* const kSysTick = reinterpret_cast<SysTickRegs*>(0xE000E010u);
constexpr std::uint32_t kReload = 0x00FFFFFFu;  // 24-bit counter
constexpr unsigned kInstructionsPerTick = 40;    // 1 GHz virtual instruction clock / 25 MHz SysTick
constexpr std::uint32_t kPaint = 0xC5AC5AC5u;

volatile std::uint32_t g_wraps = 0;

inline std::uintptr_t current_sp() {
  std::uintptr_t sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  return sp;
}

}  // namespace

extern "C" void SysTick_Handler() { g_wraps = g_wraps + 1; }

namespace cvs::fw {

void platform_init() noexcept {
  kSysTick->csr = 0;
  kSysTick->rvr = kReload;
  kSysTick->cvr = 0;
  kSysTick->csr = 0x7;  // enable, interrupt on wrap, processor clock
}

const char* platform_name() noexcept { return "mps2-an500-cortex-m7"; }

void console_write(const char* s, std::size_t n) noexcept {
  char chunk[129];
  while (n > 0) {
    const std::size_t k = n < 128 ? n : 128;
    for (std::size_t i = 0; i < k; ++i) chunk[i] = s[i];
    chunk[k] = '\0';
    semihosting::write0(chunk);
    s += k;
    n -= k;
  }
}

void platform_exit(int status) noexcept { semihosting::exit(status); }

std::uint64_t instructions() noexcept {
  std::uint32_t w0, v, w1;
  do {
    w0 = g_wraps;
    v = kSysTick->cvr;
    w1 = g_wraps;
  } while (w0 != w1);
  const std::uint64_t ticks = static_cast<std::uint64_t>(w0) * (kReload + 1u) + (kReload - v);
  return ticks * kInstructionsPerTick;
}
bool counts_instructions() noexcept { return true; }
unsigned instruction_granularity() noexcept { return kInstructionsPerTick; }

void stack_paint() noexcept {
  // paint from the bottom of the stack up to 64 bytes below the caller's stack pointer
  std::uint32_t* p = __stack_bottom;
  std::uint32_t* const end = reinterpret_cast<std::uint32_t*>(current_sp() - 64u);
  while (p < end) *p++ = kPaint;
}

std::size_t stack_high_water() noexcept {
  const std::uint32_t* p = __stack_bottom;
  while (p < __stack_top && *p == kPaint) ++p;
  return static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(__stack_top) - reinterpret_cast<std::uintptr_t>(p));
}

std::size_t stack_in_use() noexcept {
  return static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(__stack_top) - current_sp());
}

std::size_t stack_size() noexcept {
  return static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(__stack_top) -
                                  reinterpret_cast<std::uintptr_t>(__stack_bottom));
}

}  // namespace cvs::fw
