// The trapping allocator's own test: this program allocates, so it must die with the trap's
// message (ctest expects it). Built twice: CVS_FW_TRAP_VIA_NEW=1 (operator new) and 0 (malloc).
#include <cstdlib>
#include <new>

#include "cvs_fw/platform.hpp"
#include "cvs_fw/text.hpp"

int main() {
  cvs::fw::platform_init();
  cvs::fw::Line().s("heap-trap-check: allocating through ").s(CVS_FW_TRAP_VIA_NEW ? "operator new" : "malloc").end();
  volatile std::size_t n = 64;
#if CVS_FW_TRAP_VIA_NEW
  void* p = ::operator new(n);
#else
  void* p = std::malloc(n);
#endif
  cvs::fw::Line().s("heap-trap-check: NOT TRAPPED, got a block at ").u(reinterpret_cast<std::uintptr_t>(p)).end();
  cvs::fw::platform_exit(0);
}
