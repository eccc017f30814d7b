#include "tools/allocation_counter/allocation_counter.h"

#include <cerrno>
#include <cstddef>
#include <memory>

namespace {

// Per thread: how many counters are alive, and allocations seen while one was.
thread_local int t_counting = 0;
thread_local long t_allocations = 0;

inline void CountAllocation() {
  if (t_counting > 0) ++t_allocations;
}

}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// The sanitizer runtime's hook API (declared by hand: GCC ships no header for it). The hook runs
// on the allocating thread.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void OnMalloc(const volatile void*, size_t) { CountAllocation(); }
void OnFree(const volatile void*) {}
const int kHooksInstalled = __sanitizer_install_malloc_and_free_hooks(OnMalloc, OnFree);
}  // namespace
#else
// glibc's own entry points, so the replacements can forward to the real allocator.
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);

void* malloc(size_t size) {
  CountAllocation();
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  CountAllocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
  CountAllocation();
  return __libc_realloc(p, size);
}
void* memalign(size_t alignment, size_t size) {
  CountAllocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  CountAllocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  CountAllocation();
  void* p = __libc_memalign(alignment, size);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

namespace burrow::tools {

AllocationCounter::AllocationCounter() : start_(t_allocations) { ++t_counting; }
AllocationCounter::~AllocationCounter() { --t_counting; }
long AllocationCounter::count() const { return t_allocations - start_; }

bool AllocationCounter::Works() {
  AllocationCounter counter;
  auto* volatile probe = new int(7);  // volatile: the compiler may not elide the allocation
  const bool seen = counter.count() >= 1 && *probe == 7;
  delete probe;
  return seen;
}

}  // namespace burrow::tools
