#include "monocap/util/parallel.h"

#include <algorithm>

// The library is built with OpenCV's thread pool (MONOCAP_PARALLEL_OPENCV,
// src/monocap/CMakeLists.txt); without it (the fuzz targets' OpenCV-free
// library) every loop runs in the calling thread.
#if MONOCAP_PARALLEL_OPENCV
#include <opencv2/core.hpp>
#endif

namespace monocap {

int ResolveNumThreads(int requested) {
#if MONOCAP_PARALLEL_OPENCV
  return requested > 0 ? requested : std::max(1, cv::getNumThreads());
#else
  return requested > 0 ? requested : 1;
#endif
}

namespace internal {

int ParallelRanges(int begin, int end, int num_threads, int min_items) {
  if (end <= begin) return 0;
  return std::min(ResolveNumThreads(num_threads),
                  (end - begin + min_items - 1) / std::max(1, min_items));
}

void ParallelForOnPool(int begin, int end, int ranges, const std::function<void(int, int)>& body) {
#if MONOCAP_PARALLEL_OPENCV
  cv::parallel_for_(
      cv::Range(begin, end), [&](const cv::Range& r) { body(r.start, r.end); }, ranges);
#else
  // The same ranges, one after the other.
  for (int i = 0; i < ranges; ++i) {
    const int b = begin + static_cast<int>(static_cast<long long>(end - begin) * i / ranges);
    const int e = begin + static_cast<int>(static_cast<long long>(end - begin) * (i + 1) / ranges);
    if (e > b) body(b, e);
  }
#endif
}

}  // namespace internal

}  // namespace monocap
