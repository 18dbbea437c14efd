// Lists gathered in parallel and joined in order: a sweep split into ranges of an index (z
// slabs of a grid, ranges of a list) where each range appends what it finds to its own list,
// the lists joined in range order. The result is the list one serial sweep in increasing index
// gives, whatever the threads: the stages that use it stay deterministic.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace skelform {

// f(begin, end, out) appends to `out` what the indices [begin, end) give, in increasing index;
// [0, n) is cut into ranges of `grain` indices (the last one shorter) that run in parallel, and
// their lists are returned joined in index order.
template <typename T, typename F>
std::vector<T> gather_in_order(std::size_t n, std::size_t grain, F&& f) {
  if (grain == 0) grain = 1;
  const std::size_t chunks = (n + grain - 1) / grain;
  std::vector<std::vector<T>> parts(chunks);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) f(c * grain, std::min(n, (c + 1) * grain), parts[c]);
  });
  std::size_t total = 0;
  for (const auto& p : parts) total += p.size();
  std::vector<T> out;
  out.reserve(total);
  for (auto& p : parts) {
    out.insert(out.end(), p.begin(), p.end());
    p = {};
  }
  return out;
}

}  // namespace skelform
