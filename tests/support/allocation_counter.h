#pragma once
// AllocationCounter: counts the heap allocations the calling thread makes while it is alive, to
// prove that real-time code (Session::Run, PolicyRuntime::Step, the control cycle) allocates
// nothing. Linking burrow_test_support replaces the global operator new/delete family and, outside
// sanitizer builds, the C allocation functions (malloc, calloc, realloc, posix_memalign,
// aligned_alloc, memalign), which Eigen and C libraries use directly. Under ASan only operator new
// is counted: ASan owns malloc there.

namespace burrow::testing {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  // Allocations by this thread since construction.
  long count() const;

 private:
  long start_;
};

}  // namespace burrow::testing
