// No heap on the target: every allocation entry point of newlib and of C++ traps. A firmware image
// that links this file and runs the pipeline to its pass string has proven that the pipeline
// allocates nothing -- not "by inspection", by construction: there is no allocator to fall back on
// (no _sbrk either), and these definitions replace the library's (a duplicate would not link).
#include <cstddef>
#include <new>

#include "semihosting.hpp"

namespace {
[[noreturn]] void heap_trap(const char* who) {
  cvs::fw::semihosting::write0("FATAL: heap allocation attempted (");
  cvs::fw::semihosting::write0(who);
  cvs::fw::semihosting::write0(") -- the embedded build has no heap\n");
  cvs::fw::semihosting::exit(4);
}
}  // namespace

extern "C" {
struct _reent;
void* malloc(std::size_t) { heap_trap("malloc"); }
void* calloc(std::size_t, std::size_t) { heap_trap("calloc"); }
void* realloc(void*, std::size_t) { heap_trap("realloc"); }
void* memalign(std::size_t, std::size_t) { heap_trap("memalign"); }
void* aligned_alloc(std::size_t, std::size_t) { heap_trap("aligned_alloc"); }
int posix_memalign(void**, std::size_t, std::size_t) { heap_trap("posix_memalign"); }
void free(void* p) { if (p != nullptr) heap_trap("free"); }
void* _malloc_r(_reent*, std::size_t) { heap_trap("_malloc_r"); }
void* _calloc_r(_reent*, std::size_t, std::size_t) { heap_trap("_calloc_r"); }
void* _realloc_r(_reent*, void*, std::size_t) { heap_trap("_realloc_r"); }
void* _memalign_r(_reent*, std::size_t, std::size_t) { heap_trap("_memalign_r"); }
void _free_r(_reent*, void* p) { if (p != nullptr) heap_trap("_free_r"); }
void* _sbrk(int) { heap_trap("_sbrk"); }
void* _sbrk_r(_reent*, int) { heap_trap("_sbrk_r"); }
// a pure virtual call or a failed assertion has nowhere to go either
void __cxa_pure_virtual() { heap_trap("__cxa_pure_virtual (not an allocation: a pure virtual call)"); }
void abort() {
  cvs::fw::semihosting::write0("FATAL: abort()\n");
  cvs::fw::semihosting::exit(6);
}
}

void* operator new(std::size_t) { heap_trap("operator new"); }
void* operator new[](std::size_t) { heap_trap("operator new[]"); }
void* operator new(std::size_t, const std::nothrow_t&) noexcept { heap_trap("operator new(nothrow)"); }
void* operator new[](std::size_t, const std::nothrow_t&) noexcept { heap_trap("operator new[](nothrow)"); }
void* operator new(std::size_t, std::align_val_t) { heap_trap("operator new(align)"); }
void* operator new[](std::size_t, std::align_val_t) { heap_trap("operator new[](align)"); }
void operator delete(void* p) noexcept { if (p != nullptr) heap_trap("operator delete"); }
void operator delete[](void* p) noexcept { if (p != nullptr) heap_trap("operator delete[]"); }
void operator delete(void* p, std::size_t) noexcept { if (p != nullptr) heap_trap("operator delete(sized)"); }
void operator delete[](void* p, std::size_t) noexcept { if (p != nullptr) heap_trap("operator delete[](sized)"); }
void operator delete(void* p, std::align_val_t) noexcept { if (p != nullptr) heap_trap("operator delete(align)"); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { if (p != nullptr) heap_trap("operator delete(sized, align)"); }
