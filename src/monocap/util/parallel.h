// Parallel loops over independent items (frames), on OpenCV's thread pool
// (TBB in Debian's OpenCV). The body must write only the outputs of the
// items of its range, so the result is the same for every thread count and
// every partition; exceptions thrown by the body reach the caller.
#pragma once

#include <functional>

namespace monocap {

// Threads a loop may use: `requested` when positive, else every core the
// thread pool has (OpenCV's default, or what cv::setNumThreads set).
int ResolveNumThreads(int requested);

namespace internal {
// The number of ranges ParallelFor splits [begin, end) into (1: serial).
int ParallelRanges(int begin, int end, int num_threads, int min_items);
void ParallelForOnPool(int begin, int end, int ranges, const std::function<void(int, int)>& body);
}  // namespace internal

// Calls body(b, e) on disjoint ranges covering [begin, end): in the calling
// thread when num_threads resolves to 1 or the range has fewer than
// `min_items` items, else on up to that many threads, one range each.
template <typename Body>
void ParallelFor(int begin, int end, int num_threads, Body&& body, int min_items = 64) {
  const int ranges = internal::ParallelRanges(begin, end, num_threads, min_items);
  if (ranges <= 1) {
    if (end > begin) body(begin, end);
    return;
  }
  internal::ParallelForOnPool(begin, end, ranges, body);
}

}  // namespace monocap
