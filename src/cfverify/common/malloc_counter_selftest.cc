// Linked into every no-allocation test executable with the counter (common/CMakeLists.txt):
// proves, in that executable, that the counter sees an allocation it must see.
#include <vector>

#include <gtest/gtest.h>

#include "cfverify/common/malloc_counter.h"

namespace cfverify::testing {
namespace {

std::vector<double>* g_escape = nullptr;  // keeps the compiler from eliding the allocation

TEST(NoAllocation, CounterSeesAllocations) {
  if (!CFVERIFY_COUNT_MALLOC) GTEST_SKIP() << "malloc is owned by the sanitizer";
  const long n = CountAllocations([] { g_escape = new std::vector<double>(100); });
  delete g_escape;
  EXPECT_GE(n, 2);
}

}  // namespace
}  // namespace cfverify::testing
