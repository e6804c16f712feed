// What a board gives the test firmware: a console, an exit code, an instruction counter and a
// stack high-water mark. Two implementations: platform/mps2_an500 (bare-metal Cortex-M7 under
// QEMU, semihosting) and platform/hosted (Linux/x86-64 or aarch64, stdio).
#pragma once
#include <cstddef>
#include <cstdint>

namespace cvs::fw {

/// Bring the board up far enough for the rest of this interface (timers, console).
void platform_init() noexcept;
const char* platform_name() noexcept;

/// Write n bytes to the console (no allocation, no stdio buffering).
void console_write(const char* s, std::size_t n) noexcept;

/// Leave the program with an exit status (0 = pass).
[[noreturn]] void platform_exit(int status) noexcept;

/// Instructions retired since platform_init(), or 0 when the platform cannot count them.
/// mps2-an500 under QEMU -icount shift=0: SysTick at 25 MHz ticks once per 40 instructions.
std::uint64_t instructions() noexcept;
bool counts_instructions() noexcept;
/// Resolution of instructions() [instructions].
unsigned instruction_granularity() noexcept;

/// Stack painting: fill the unused stack below the caller's frame with a pattern, then
/// stack_high_water() reports the deepest use [bytes from the top of the stack] since.
/// Both are no-ops returning 0 on platforms without a known stack region.
void stack_paint() noexcept;
std::size_t stack_high_water() noexcept;
/// Bytes of stack in use at the caller (top of the stack down to its stack pointer).
std::size_t stack_in_use() noexcept;
std::size_t stack_size() noexcept;

}  // namespace cvs::fw
