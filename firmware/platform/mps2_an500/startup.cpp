// Reset and exception vectors of a Cortex-M7 (QEMU mps2-an500; the same code serves any M7 board
// whose flash starts at 0 with the vector table): copy .data, clear .bss, enable the FPU, run
// the static constructors, call main().
#include <cstdint>
#include <cstring>

#include "semihosting.hpp"

extern "C" {
// from the linker script (mps2_an500.ld)
extern std::uint32_t __stack_top[];
extern std::uint32_t __data_load[], __data_start[], __data_end[];
extern std::uint32_t __bss_start[], __bss_end[];
extern void (*__preinit_array_start[])(), (*__preinit_array_end[])();
extern void (*__init_array_start[])(), (*__init_array_end[])();

int main();
void Reset_Handler();
void Default_Handler();
void HardFault_Handler();
void SysTick_Handler();  // platform.cpp
}

namespace {

[[noreturn]] void fault(const char* what) {
  cvs::fw::semihosting::write0("FATAL: ");
  cvs::fw::semihosting::write0(what);
  cvs::fw::semihosting::write0("\n");
  cvs::fw::semihosting::exit(3);
}

// Runs with the FPU on; kept out of line so that no FP instruction precedes the CPACR write.
[[noreturn]] __attribute__((noinline)) void start_c_runtime() {
  for (std::uint32_t *s = __data_load, *d = __data_start; d < __data_end;) *d++ = *s++;
  for (std::uint32_t* d = __bss_start; d < __bss_end;) *d++ = 0;
  for (auto* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (auto* f = __init_array_start; f < __init_array_end; ++f) (*f)();
  const int status = main();
  cvs::fw::semihosting::exit(status);
}

}  // namespace

extern "C" void Reset_Handler() {
  // CPACR: full access to CP10 and CP11 (the FPU) before the first floating-point instruction.
  volatile std::uint32_t* const cpacr = reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u);
  *cpacr = *cpacr | (0xFu << 20);
  asm volatile("dsb\n\tisb" ::: "memory");
  start_c_runtime();
}

extern "C" void Default_Handler() { fault("unexpected exception"); }
extern "C" void HardFault_Handler() { fault("HardFault"); }
extern "C" void MemManage_Handler() { fault("MemManage fault"); }
extern "C" void BusFault_Handler() { fault("BusFault"); }
extern "C" void UsageFault_Handler() { fault("UsageFault (e.g. FPU disabled, unaligned or undefined instruction)"); }

// The vector table: initial stack pointer, then the system exceptions 1..15.
using Vector = void (*)();
extern "C" __attribute__((section(".vectors"), used)) const Vector g_vectors[16] = {
    reinterpret_cast<Vector>(__stack_top),
    Reset_Handler,
    Default_Handler,     // NMI
    HardFault_Handler,
    MemManage_Handler,
    BusFault_Handler,
    UsageFault_Handler,
    nullptr, nullptr, nullptr, nullptr,
    Default_Handler,     // SVCall
    Default_Handler,     // DebugMonitor
    nullptr,
    Default_Handler,     // PendSV
    SysTick_Handler,
};
