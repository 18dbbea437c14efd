// Segment weights (tube_skinning.h).
#include "tube_skinning.h"

#include <algorithm>
#include <cmath>

namespace skelform::sketch::detail {

std::vector<double> segment_weights(const std::vector<double>& arcs, const std::vector<double>& key_arc,
                                    const std::vector<double>& window, bool closed) {
  const int m = int(key_arc.size()) - 1;
  std::vector<double> w(arcs.size() * std::size_t(std::max(m, 0)), 0.0);
  if (m <= 0) return w;
  auto seg_len = [&](int i) { return key_arc[std::size_t(i + 1)] - key_arc[std::size_t(i)]; };
  // Effective half-width at joint i (between segment i-1 and i; joint 0 and m coincide when closed).
  std::vector<double> half(std::size_t(m + 1), 0.0);
  for (int i = 0; i <= m; ++i) {
    const bool joint = closed ? true : (i > 0 && i < m);
    if (!joint) continue;
    const int before = (i == 0) ? m - 1 : i - 1;
    const int after = (i == m) ? 0 : i;
    const double wi = window[std::size_t(i == m ? 0 : i)];
    half[std::size_t(i)] = std::max(0.0, std::min({wi, 0.25 * seg_len(before), 0.25 * seg_len(after)}));
  }
  const double total = key_arc.back();
  for (std::size_t v = 0; v < arcs.size(); ++v) {
    double s = arcs[v];
    if (closed && total > 0) {
      s = std::fmod(s, total);
      if (s < 0) s += total;
    }
    s = std::clamp(s, key_arc.front(), key_arc.back());
    int seg = int(std::upper_bound(key_arc.begin(), key_arc.end(), s) - key_arc.begin()) - 1;
    seg = std::clamp(seg, 0, m - 1);
    double* row = &w[v * std::size_t(m)];
    const double from_start = s - key_arc[std::size_t(seg)];
    const double to_end = key_arc[std::size_t(seg + 1)] - s;
    const double hs = half[std::size_t(seg)], he = half[std::size_t(seg + 1)];
    if (hs > 0 && from_start < hs) {
      const double t = from_start / hs;
      const int other = seg == 0 ? m - 1 : seg - 1;
      row[seg] += 0.5 + 0.5 * t;
      row[other] += 0.5 - 0.5 * t;
    } else if (he > 0 && to_end < he) {
      const double t = to_end / he;
      const int other = seg == m - 1 ? 0 : seg + 1;
      row[seg] += 0.5 + 0.5 * t;
      row[other] += 0.5 - 0.5 * t;
    } else {
      row[seg] = 1.0;
    }
  }
  return w;
}

}  // namespace skelform::sketch::detail
