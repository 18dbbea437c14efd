// Private helper of the parts family: the statistics both the walk (decompose.cpp) and the cut
// justification use. Voxel moments of a part (count, first and second moments; additive, so a
// merged part's are the sums of its pieces') and the spreads along their principal axes, which
// tell a plate (thin in one direction) from a tube or a body; the median of a sample.
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "skelform/voxel/voxel_grid.h"

namespace skelform {
namespace detail {

// Median (mean of the middle two for an even count); 0 for an empty sample.
inline double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct VoxelMoments {
  double n = 0;
  std::array<double, 3> s{0, 0, 0};
  std::array<double, 6> ss{0, 0, 0, 0, 0, 0};  // xx yy zz xy xz yz

  void add(const Voxel& v) {
    n += 1;
    for (int a = 0; a < 3; ++a) s[a] += v[a];
    ss[0] += double(v[0]) * v[0];
    ss[1] += double(v[1]) * v[1];
    ss[2] += double(v[2]) * v[2];
    ss[3] += double(v[0]) * v[1];
    ss[4] += double(v[0]) * v[2];
    ss[5] += double(v[1]) * v[2];
  }
  void add(const VoxelMoments& o) {
    n += o.n;
    for (int a = 0; a < 3; ++a) s[a] += o.s[a];
    for (int a = 0; a < 6; ++a) ss[a] += o.ss[a];
  }
  // Centroid of the voxel positions (needs n >= 1).
  Eigen::Vector3d mean() const { return Eigen::Vector3d(s[0], s[1], s[2]) / n; }
  // Covariance of the voxel positions (needs n >= 1).
  Eigen::Matrix3d covariance() const {
    const double mx = s[0] / n, my = s[1] / n, mz = s[2] / n;
    Eigen::Matrix3d c;
    c(0, 0) = ss[0] / n - mx * mx;
    c(1, 1) = ss[1] / n - my * my;
    c(2, 2) = ss[2] / n - mz * mz;
    c(0, 1) = c(1, 0) = ss[3] / n - mx * my;
    c(0, 2) = c(2, 0) = ss[4] / n - mx * mz;
    c(1, 2) = c(2, 1) = ss[5] / n - my * mz;
    return c;
  }
  // Principal axes as columns, largest spread first.
  Eigen::Matrix3d principal_axes() const {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(covariance());
    Eigen::Matrix3d a;
    for (int i = 0; i < 3; ++i) a.col(i) = es.eigenvectors().col(2 - i);
    return a;
  }
  // Standard deviations along the principal axes, largest first.
  std::array<double, 3> principal_sd() const {
    if (n < 2) return {0, 0, 0};
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(covariance(), Eigen::EigenvaluesOnly);
    const Eigen::Vector3d ev = es.eigenvalues();  // ascending
    return {std::sqrt(std::max(0.0, ev[2])), std::sqrt(std::max(0.0, ev[1])), std::sqrt(std::max(0.0, ev[0]))};
  }
};

// A plate: the thinnest spread at most `ratio` x the middle one.
inline bool is_plate(const std::array<double, 3>& sd, double ratio) { return sd[1] > 0 && sd[2] <= ratio * sd[1]; }

}  // namespace detail
}  // namespace skelform
