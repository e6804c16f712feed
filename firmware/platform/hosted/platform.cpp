// Hosted platform (Linux on x86-64 or aarch64, also under qemu-user): stdout and the exit code.
// No instruction counter and no stack painting here: the host's instruction counts come from
// valgrind --tool=callgrind, the stack budget from the Cortex-M7 build.
#include <unistd.h>

#include <cstdlib>

#include "cvs_fw/platform.hpp"

namespace cvs::fw {

void platform_init() noexcept {}

const char* platform_name() noexcept {
#if defined(__aarch64__)
  return "linux-aarch64";
#elif defined(__x86_64__)
  return "linux-x86_64";
#else
  return "hosted";
#endif
}

void console_write(const char* s, std::size_t n) noexcept {
  while (n > 0) {
    const ssize_t k = ::write(1, s, n);
    if (k <= 0) return;
    s += k;
    n -= static_cast<std::size_t>(k);
  }
}

void platform_exit(int status) noexcept { std::_Exit(status); }

std::uint64_t instructions() noexcept { return 0; }
bool counts_instructions() noexcept { return false; }
unsigned instruction_granularity() noexcept { return 0; }

void stack_paint() noexcept {}
std::size_t stack_high_water() noexcept { return 0; }
std::size_t stack_in_use() noexcept { return 0; }
std::size_t stack_size() noexcept { return 0; }

}  // namespace cvs::fw
