// Stage 8 (§3.2.3.3, Eq. 3.1-3.5): the distortion of every slice against what covers it.
//
// Distortion terms at slice L_i covered by d-cylinder C (centre and radii interpolated
// linearly in x between C's rings):
//  psi1 (Eq. 3.1-3.2): mean over the slice's surface samples of | |v - Center| - Radius(v) |,
//       Radius(v) the ellipse radius in v's direction. The samples are represented by the
//       slice's angular profile (BodySlice::profile, one point per sector at its mean distance),
//       which is what lets a re-fit run without the mesh. The dissertation leaves psi1
//       un-normalised while psi2, psi3 lie in [0, 1]; Skelform divides it by the largest
//       ellipse radius over all parts so the default equal weights mean what they say.
//  psi2 (Eq. 3.3): |SK_i - Center| / max over parts of maxCenterDistance(P_k) (largest pairwise
//       distance of a part's slice centres in the slice plane). The denominator is floored at
//       a quarter of the largest radius and at two voxels: for a model of straight parts it
//       would otherwise be the sampling noise of the centres (~0.1 voxel), and psi2 would blow
//       that noise up to [0, 1] and spend the budget on it.
//  psi3 (Eq. 3.4): ((origSliceSize + cSliceSize) - 2 overlap) / (2 maxSliceSize), slice sizes
//       and overlap from the bounding rectangles centre +- radii (the dissertation's estimate).
#include "distortion.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "ring_fit.h"

namespace skelform {
namespace detail {

SliceDistortion slice_distortion(const PartState& st, int j, double cy, double cz, double ca, double cb,
                                 const Normalisers& nm, const std::array<double, 3>& w) {
  const SliceGeom& S = st.slices[std::size_t(j)];
  // psi1 from the sector profile.
  const std::vector<double>& prof = st.shape->slices[std::size_t(j)].profile;
  // A slice continued into the parent (continue_joint_ends_into_parents) is its new ellipse.
  const bool continued = std::size_t(j) < st.continued.size() && st.continued[std::size_t(j)];
  double psi1 = 0;
  if (!prof.empty()) {
    const int K = int(prof.size());
    const std::vector<std::array<double, 2>>& dirs = sector_directions(K);
    for (int k = 0; k < K; ++k) {
      const double dk0 = dirs[std::size_t(k)][0], dk1 = dirs[std::size_t(k)][1];
      const double rk = continued ? ellipse_radius(S.a, S.b, dk0, dk1, 1.0) : prof[std::size_t(k)];
      const double py = S.cy + rk * dk0;
      const double pz = S.cz + rk * dk1;
      const double dy = py - cy, dz = pz - cz;
      const double rho = std::sqrt(dy * dy + dz * dz);
      psi1 += std::abs(rho - ellipse_radius(ca, cb, dy, dz, rho));
    }
    psi1 /= K;
  }
  psi1 /= nm.n1;
  const double psi2 = std::hypot(S.cy - cy, S.cz - cz) / nm.n2;
  const double orig = 4.0 * S.a * S.b, cyl = 4.0 * ca * cb;
  const double oy = std::max(0.0, std::min(cy + ca, S.cy + S.a) - std::max(cy - ca, S.cy - S.a));
  const double oz = std::max(0.0, std::min(cz + cb, S.cz + S.b) - std::max(cz - cb, S.cz - S.b));
  const double psi3 = std::max(0.0, orig + cyl - 2.0 * oy * oz) / nm.n3;
  return SliceDistortion{psi1, psi2, psi3, w[0] * psi1 + w[1] * psi2 + w[2] * psi3};
}

void evaluate_segment(PartState& st, int ra, int rb, const Normalisers& nm, const std::array<double, 3>& w) {
  const std::size_t ka = std::size_t(std::lower_bound(st.rings.begin(), st.rings.end(), ra) - st.rings.begin());
  const std::size_t kb = (ra == rb) ? ka : ka + 1;
  const RingShape& A = st.ring_shapes[ka];
  const RingShape& B = st.ring_shapes[kb];
  const double xa = st.ring_pos[ka], xb = st.ring_pos[kb];
  for (int j = ra; j <= rb; ++j) {
    const SliceGeom& S = st.slices[std::size_t(j)];
    double t = xb > xa ? (S.x - xa) / (xb - xa) : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    const double cy = A.cy + t * (B.cy - A.cy), cz = A.cz + t * (B.cz - A.cz);
    const double ca = A.alpha + t * (B.alpha - A.alpha), cb = A.beta + t * (B.beta - A.beta);
    st.err[std::size_t(j)] = slice_distortion(st, j, cy, cz, ca, cb, nm, w);
  }
}

// The slices beyond a capped end's ring against the dome (Eq. 3.1-3.5 with the dome's
// cross-section r(x) = R sqrt(1 - ((x - x_ring) / depth)^2) in place of the frustum's), so the
// split selection sees what the dome covers.
void evaluate_cap(PartState& st, int end, const Normalisers& nm, const std::array<double, 3>& w) {
  const auto [j0, j1] = cap_slices(st, end);
  if (j0 >= j1) return;
  const std::size_t k = end == 0 ? 0 : st.rings.size() - 1;
  const RingShape& r = st.ring_shapes[k];
  for (int j = j0; j < j1; ++j) {
    const double f = dome_factor(st.slices[std::size_t(j)].x, st.ring_pos[k], st.ends[std::size_t(end)].x_tip);
    st.err[std::size_t(j)] = slice_distortion(st, j, r.cy, r.cz, f * r.alpha, f * r.beta, nm, w);
  }
}

void evaluate_part(PartState& st, RingRadii mode, const Normalisers& nm, const std::array<double, 3>& w) {
  solve_ring_shapes(st, mode);
  for (std::size_t k = 0; k + 1 < st.rings.size(); ++k) evaluate_segment(st, st.rings[k], st.rings[k + 1], nm, w);
  if (st.rings.size() == 2 && st.rings[0] == st.rings[1]) evaluate_segment(st, 0, 0, nm, w);
  for (int end = 0; end < 2; ++end) evaluate_cap(st, end, nm, w);
}

double mean_error(const std::vector<PartState*>& parts, std::size_t total_slices) {
  double s = 0;
  for (PartState* st : parts)
    for (const auto& e : st->err) s += e.error;
  return s / double(std::max<std::size_t>(1, total_slices));
}

}  // namespace detail
}  // namespace skelform
