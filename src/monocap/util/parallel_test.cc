#include "monocap/util/parallel.h"

#include <atomic>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace monocap {
namespace {

TEST(ParallelFor, CoversEveryItemOnce) {
  for (int threads : {-1, 1, 2, 5})
    for (int n : {0, 1, 63, 64, 65, 1000}) {
      std::vector<int> hits(n, 0);
      std::atomic<int> calls{0};
      ParallelFor(0, n, threads, [&](int b, int e) {
        ++calls;
        EXPECT_LT(b, e);
        for (int i = b; i < e; ++i) ++hits[i];
      }, 16);
      for (int i = 0; i < n; ++i) ASSERT_EQ(hits[i], 1) << "n " << n << " threads " << threads;
      if (n == 0) EXPECT_EQ(calls, 0);
      if (threads == 1 && n > 0) EXPECT_EQ(calls, 1);  // serial: one range, this thread
    }
}

TEST(ParallelFor, SplitsOnlyRangesWorthIt) {
  EXPECT_EQ(internal::ParallelRanges(0, 10, 4, 64), 1);
  EXPECT_EQ(internal::ParallelRanges(0, 1000, 4, 64), 4);
  EXPECT_EQ(internal::ParallelRanges(0, 100, 4, 64), 2);
  EXPECT_EQ(internal::ParallelRanges(5, 5, 4, 64), 0);
  EXPECT_GE(ResolveNumThreads(-1), 1);
  EXPECT_EQ(ResolveNumThreads(3), 3);
}

TEST(ParallelFor, ExceptionsReachTheCaller) {
  EXPECT_THROW(ParallelFor(0, 1000, 2, [](int b, int) {
                 if (b > 0) throw std::runtime_error("range failed");
               }, 16),
               std::exception);
  EXPECT_THROW(ParallelFor(0, 10, 1, [](int, int) { throw std::runtime_error("serial"); }),
               std::runtime_error);
}

}  // namespace
}  // namespace monocap
