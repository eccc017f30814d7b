#pragma once
// AllocationCounter: counts the heap allocations the calling thread makes while it is alive — the
// proof (in tests) and the report (burrow-infer bench) that real-time code (Session::Run,
// PolicyRuntime::Step, the control cycle) allocates nothing.
//
// Linking burrow_allocation_counter makes every allocation observable: plain glibc builds
// interpose the malloc family (operator new ends in malloc); sanitizer builds, whose runtime owns
// malloc, use its allocation hook. Only allocations of the counting thread count, so DDS receive
// threads or a logger running beside the measured code do not. Link it into executables only.

namespace burrow::tools {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  // Allocations by this thread since construction.
  long count() const;

  // True when a known allocation is seen, so that a zero count proves something.
  static bool Works();

 private:
  long start_;
};

}  // namespace burrow::tools
