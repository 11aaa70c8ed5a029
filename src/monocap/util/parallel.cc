#include "monocap/util/parallel.h"

#include <algorithm>

#include <opencv2/core.hpp>

namespace monocap {

int ResolveNumThreads(int requested) {
  return requested > 0 ? requested : std::max(1, cv::getNumThreads());
}

namespace internal {

int ParallelRanges(int begin, int end, int num_threads, int min_items) {
  if (end <= begin) return 0;
  return std::min(ResolveNumThreads(num_threads),
                  (end - begin + min_items - 1) / std::max(1, min_items));
}

void ParallelForOnPool(int begin, int end, int ranges, const std::function<void(int, int)>& body) {
  cv::parallel_for_(
      cv::Range(begin, end), [&](const cv::Range& r) { body(r.start, r.end); }, ranges);
}

}  // namespace internal

}  // namespace monocap
