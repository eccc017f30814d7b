#include "tools/burrow_infer/allocation_counter.h"

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <vector>

// Allocation counter: every heap allocation (operator new ends in malloc too) is counted while
// g_counting is set. Plain builds interpose glibc's malloc family; sanitizer builds, whose runtime
// owns malloc, use its allocation hook instead.
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
void CountAllocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// The sanitizer runtime's hook API (declared by hand: GCC ships no header for it).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void OnMalloc(const volatile void*, size_t) { CountAllocation(); }
void OnFree(const volatile void*) {}
const int kHooksInstalled = __sanitizer_install_malloc_and_free_hooks(OnMalloc, OnFree);
}  // namespace
#else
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
void* aligned_alloc(size_t alignment, size_t size) {
  CountAllocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  CountAllocation();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : ENOMEM;
}
}
#endif

namespace burrow::policy::engine {

long CountAllocations(const std::function<void()>& body) {
  g_allocations = 0;
  g_counting = true;
  body();
  g_counting = false;
  return g_allocations.load();
}

bool AllocationCounterWorks() {
  std::vector<float>* probe = nullptr;
  const long seen = CountAllocations([&] { probe = new std::vector<float>(64, 1.0f); });
  const bool ok = seen >= 1 && (*probe)[63] == 1.0f;
  delete probe;
  return ok;
}

}  // namespace burrow::policy::engine
