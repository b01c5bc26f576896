#pragma once

// Allocation counting for the no-allocation tests (tests only). Linking malloc_counter.cc into
// an executable replaces malloc & co. (glibc forwards every call to __libc_malloc & co.) and
// counts the calls made while counting is on, so allocations anywhere, Eigen, KDL and FCL
// included, are seen. Under AddressSanitizer, which owns malloc, nothing is replaced and
// MallocCountingAvailable() is false: such tests skip themselves. Likewise under ThreadSanitizer.

namespace cfverify::testing {

bool MallocCountingAvailable();
void StartCountingAllocations();
long StopCountingAllocations();  // the number of allocations since the start

// Counts the allocations made by `body`.
template <typename F>
long CountAllocations(F&& body) {
  StartCountingAllocations();
  body();
  return StopCountingAllocations();
}

}  // namespace cfverify::testing

#define CFVERIFY_COUNT_MALLOC (::cfverify::testing::MallocCountingAvailable())
