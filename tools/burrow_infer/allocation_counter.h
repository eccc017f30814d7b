#pragma once
// Counts heap allocations (malloc family, hence operator new too) made by a piece of code, to
// prove (tests) and report (burrow-infer bench) that the engine's Run() allocates nothing.
// Linking this file replaces malloc in the executable (plain builds, glibc) or installs the
// sanitizer's allocation hook (ASan builds).

#include <functional>

namespace burrow::policy::engine {

// Heap allocations made while body() ran (on any thread).
long CountAllocations(const std::function<void()>& body);

// True when the counter sees a known allocation, so that a zero count proves something.
bool AllocationCounterWorks();

}  // namespace burrow::policy::engine
