#include "tests/support/allocation_counter.h"

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {

// Where the C allocation functions are replaced (below), they count, and operator new (which calls
// them) must not count again.
#if !defined(__SANITIZE_ADDRESS__) && defined(__GLIBC__)
#define BURROW_COUNT_C_ALLOCATIONS 1
constexpr bool kNewCounts = false;
#else
constexpr bool kNewCounts = true;
#endif

thread_local long allocations = 0;
thread_local int counting = 0;

inline void Count() {
  if (counting > 0) ++allocations;
}

void* NewOrThrow(std::size_t size) {
  if (kNewCounts) Count();
  void* p = std::malloc(size == 0 ? 1 : size);
  if (!p) throw std::bad_alloc();
  return p;
}

void* AlignedNewOrThrow(std::size_t size, std::align_val_t align) {
  if (kNewCounts) Count();
  void* p = nullptr;
  const std::size_t alignment = static_cast<std::size_t>(align) < sizeof(void*) ? sizeof(void*)
                                                                                : static_cast<std::size_t>(align);
  if (posix_memalign(&p, alignment, size == 0 ? 1 : size) != 0) throw std::bad_alloc();
  return p;
}

}  // namespace

namespace burrow::testing {

AllocationCounter::AllocationCounter() : start_(allocations) { ++counting; }
AllocationCounter::~AllocationCounter() { --counting; }
long AllocationCounter::count() const { return allocations - start_; }

}  // namespace burrow::testing

// operator new/delete: every form routes through NewOrThrow / AlignedNewOrThrow.
void* operator new(std::size_t size) { return NewOrThrow(size); }
void* operator new[](std::size_t size) { return NewOrThrow(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return NewOrThrow(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return NewOrThrow(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t align) { return AlignedNewOrThrow(size, align); }
void* operator new[](std::size_t size, std::align_val_t align) { return AlignedNewOrThrow(size, align); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

#ifdef BURROW_COUNT_C_ALLOCATIONS
// glibc's own entry points, so the replacements below can forward to the real allocator.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t size) {
  Count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  Count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  Count();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  Count();
  void* p = __libc_memalign(alignment, size);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif
