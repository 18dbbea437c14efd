// Stage 2 (§2.2.2, §4.2): Palágyi & Kuba 1999, "Directional 3D thinning using 8 subiterations"
// (DGCI'99, LNCS 1568, pp. 325-336; the dissertation's [44]). Curve thinning that preserves
// topology (26-connected object, 6-connected background) and end points.
//
// Templates (docs/algorithms.md, "Thinning templates"): 7 base templates on the 3x3x3 neighbourhood, index
// x + 3y + 9z with p = (1,1,1), that delete p from the (0,0,0) corner side. The 6 axis
// permutations fixing the (0,0,0)-(2,2,2) diagonal turn them into 22 distinct templates; the 8
// subiterations apply these mirrored into the 8 octants, in the order (0,1,0), (1,0,1), (0,1,1),
// (1,0,0), (0,0,1), (1,1,0), (0,0,0), (1,1,1) (opposite octants alternate, so the skeleton
// stays centred). Within one subiteration every matching voxel is marked against the same
// image, then all marked voxels are deleted together (the algorithm is parallel per
// subiteration); passes repeat until one deletes nothing.
//
// Speed: every template needs a white 6-neighbour on its octant's side, so only border voxels
// (object voxels with a background 6-neighbour) can ever match. We keep an explicit border list
// and add the object 6-neighbours of each deleted voxel to it, so a pass costs O(border), not
// O(grid) (docs/algorithms.md: 80^3 in ~2 ms instead of 40 ms). Templates are evaluated as
// (black mask, white mask, x mask) triples on the 27-bit neighbourhood mask.
#include "skelform/voxel/thinning.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "skelform/core/ordered_parallel.h"

namespace skelform {
namespace {

struct Template {
  uint32_t black = 0;  // all must be object
  uint32_t white = 0;  // all must be background
  uint32_t x = 0;      // if non-zero: at least one must be object
  bool operator==(const Template& o) const { return black == o.black && white == o.white && x == o.x; }
  bool operator<(const Template& o) const {
    return black != o.black ? black < o.black : white != o.white ? white < o.white : x < o.x;
  }
};

constexpr int kBit(int x, int y, int z) { return x + 3 * y + 9 * z; }

// The seven base templates of Palágyi & Kuba 1999 for the (0,0,0)-side direction, as listed in
// docs/algorithms.md: 'O' black, 'o' white, 'x' at-least-one-black, '.' don't care.
const char* const kBaseTemplates[7] = {
    "oooooooooooooOxoxxooooxxoxO", "ooooooooooxxoOxoxxoxxoxOoxx", "oooooooooxxxxOxxxxxxxxOxxxx",
    "ooooooooooo.oO....oo.ooO.O.", "oooooo.......O..O.....O....", "oo.oo........OO.O.....O....",
    "ooooooooO....O...O....O....",
};

// Mirror order of the 8 subiterations (docs/algorithms.md).
const int kMirrors[8][3] = {{0, 1, 0}, {1, 0, 1}, {0, 1, 1}, {1, 0, 0}, {0, 0, 1}, {1, 1, 0}, {0, 0, 0}, {1, 1, 1}};

// Remaps template bits: new position of (x,y,z) is mirror(perm(x,y,z)).
Template transform(const Template& t, const int perm[3], const int mirror[3]) {
  Template out;
  auto map_mask = [&](uint32_t m) {
    uint32_t r = 0;
    for (int z = 0; z < 3; ++z)
      for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) {
          if (!(m >> kBit(x, y, z) & 1u)) continue;
          const int c[3] = {x, y, z};
          int n[3];
          for (int a = 0; a < 3; ++a) n[perm[a]] = c[a];
          for (int a = 0; a < 3; ++a)
            if (mirror[a]) n[a] = 2 - n[a];
          r |= 1u << kBit(n[0], n[1], n[2]);
        }
    return r;
  };
  out.black = map_mask(t.black);
  out.white = map_mask(t.white);
  out.x = map_mask(t.x);
  return out;
}

struct Direction {
  std::vector<Template> templates;  // the 22 templates of this subiteration
  uint32_t face_white = 0;          // union over templates of required-white 6-neighbours (quick reject)
  uint32_t all_white = 0;           // required white by every template (the octant's corner): quick reject
};

const std::array<Direction, 8>& directions() {
  static const std::array<Direction, 8> dirs = [] {
    std::vector<Template> base;
    for (const char* s : kBaseTemplates) {
      Template t;
      for (int i = 0; i < 27; ++i) {
        if (i == 13) continue;  // p itself: always object
        if (s[i] == 'O') t.black |= 1u << i;
        if (s[i] == 'o') t.white |= 1u << i;
        if (s[i] == 'x') t.x |= 1u << i;
      }
      base.push_back(t);
    }
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    const int identity[3] = {0, 0, 0};
    std::vector<Template> set22;
    for (const Template& t : base)
      for (const auto& p : perms) set22.push_back(transform(t, p, identity));
    std::sort(set22.begin(), set22.end());
    set22.erase(std::unique(set22.begin(), set22.end()), set22.end());
    std::array<Direction, 8> out;
    const int keep[3] = {0, 1, 2};
    const uint32_t faces = (1u << kBit(1, 1, 0)) | (1u << kBit(1, 0, 1)) | (1u << kBit(0, 1, 1)) |
                           (1u << kBit(1, 1, 2)) | (1u << kBit(1, 2, 1)) | (1u << kBit(2, 1, 1));
    for (int d = 0; d < 8; ++d) {
      out[d].all_white = ~0u;
      for (const Template& t : set22) {
        Template m = transform(t, keep, kMirrors[d]);
        out[d].templates.push_back(m);
        out[d].face_white |= m.white & faces;
        out[d].all_white &= m.white;
      }
    }
    return out;
  }();
  return dirs;
}

// ---- simple-point test on a 27-bit neighbourhood mask (bit x + 3y + 9z, p = bit 13) -----------
// Malandain & Bertrand 1992: p is simple iff T26(p, X) = 1 and T6(p, X-bar) = 1. Components are
// grown on bit masks with precomputed adjacency masks.
struct Adjacency {
  uint32_t adj26[27];  // 26-neighbours of each position inside the 3x3x3 cube (p excluded)
  uint32_t adj6[27];   // 6-neighbours, restricted to N18 (corners and p excluded)
  uint32_t n18 = 0, faces = 0;
};

const Adjacency& adjacency() {
  static const Adjacency a = [] {
    Adjacency r{};
    for (int z = 0; z < 3; ++z)
      for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) {
          const int b = kBit(x, y, z);
          const int m = std::abs(x - 1) + std::abs(y - 1) + std::abs(z - 1);
          if (m >= 1 && m <= 2) r.n18 |= 1u << b;
          if (m == 1) r.faces |= 1u << b;
          r.adj26[b] = r.adj6[b] = 0;
          for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                const int X = x + dx, Y = y + dy, Z = z + dz;
                if ((!dx && !dy && !dz) || X < 0 || Y < 0 || Z < 0 || X > 2 || Y > 2 || Z > 2) continue;
                const int nb = kBit(X, Y, Z);
                if (nb == 13) continue;
                r.adj26[b] |= 1u << nb;
                if (std::abs(dx) + std::abs(dy) + std::abs(dz) == 1) r.adj6[b] |= 1u << nb;
              }
        }
    for (int b = 0; b < 27; ++b) r.adj6[b] &= r.n18;
    return r;
  }();
  return a;
}

// Grows the component of `seed` inside `set` using the adjacency table.
uint32_t grow(uint32_t seed, uint32_t set, const uint32_t* adj) {
  uint32_t comp = seed, frontier = seed;
  while (frontier) {
    uint32_t next = 0;
    for (uint32_t f = frontier; f; f &= f - 1) next |= adj[__builtin_ctz(f)];
    next &= set & ~comp;
    comp |= next;
    frontier = next;
  }
  return comp;
}

bool is_simple_mask(uint32_t object) {
  const Adjacency& a = adjacency();
  object &= ~(1u << 13);
  if (!object) return false;  // isolated voxel
  // T26(p, X) = 1: the object neighbours form one 26-component.
  const uint32_t lowest = object & (~object + 1);
  if (grow(lowest, object, a.adj26) != object) return false;
  // T6(p, X-bar) = 1: exactly one 6-component of background in N18 touches a face of p.
  const uint32_t back = ~object & a.n18;
  const uint32_t back_faces = back & a.faces;
  if (!back_faces) return false;  // interior voxel
  const uint32_t seed = back_faces & (~back_faces + 1);
  const uint32_t comp = grow(seed, back, a.adj6);
  return (back_faces & ~comp) == 0;
}

}  // namespace

// Exposed for the unit tests through a forward declaration: the number of distinct templates
// per subiteration (22, docs/algorithms.md).
int thinning_template_count() { return int(directions()[0].templates.size()); }

ThinningResult thin_curve_skeleton(const VoxelGrid& solid, const ThinningOptions& options, const Progress& progress) {
  const GridGeometry& g = solid.geometry;
  ThinningResult result;
  result.skeleton = VoxelGrid(g);
  if (g.size() == 0) return result;
  progress.update("thin", 0.0);

  // Padded working copy: one background layer on every side, so the 26 neighbour reads need no
  // bounds checks and object voxels on the grid's outer layer see background outside.
  const int px = g.dims[0] + 2, py = g.dims[1] + 2, pz = g.dims[2] + 2;
  const std::ptrdiff_t sx = 1, sy = px, sz = std::ptrdiff_t(px) * py;
  constexpr uint8_t kObject = 1, kListed = 2;
  // Three bytes past the end: the neighbourhood mask reads each row of three as four bytes.
  std::vector<uint8_t> cell = grid_buffer<uint8_t>(std::size_t(px) * py * pz + 3, 0);
  // The sweeps over the grid (copy in, first border list, copy out) run by z slabs in parallel,
  // each writing its own cells; lists are joined in slab order (linear order, as one sweep).
  const std::size_t total = tbb::parallel_reduce(
      tbb::blocked_range<int>(0, g.dims[2]), std::size_t(0),
      [&](const tbb::blocked_range<int>& r, std::size_t n) {
        progress.check_cancel();
        for (int k = r.begin(); k != r.end(); ++k)
          for (int j = 0; j < g.dims[1]; ++j) {
            const uint8_t* src = solid.cells.data() + g.index(0, j, k);
            uint8_t* dst = cell.data() + (std::size_t(k + 1) * py + (j + 1)) * px + 1;
            for (int i = 0; i < g.dims[0]; ++i) {
              dst[i] = src[i] ? kObject : 0;
              n += src[i] != 0;
            }
          }
        return n;
      },
      std::plus<std::size_t>());
  const std::ptrdiff_t face6[6] = {-sx, sx, -sy, sy, -sz, sz};
  std::array<std::ptrdiff_t, 27> offset{};
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x) offset[kBit(x, y, z)] = (x - 1) * sx + (y - 1) * sy + (z - 1) * sz;

  // 27-bit neighbourhood mask, branch-free (random-looking data defeats branch prediction): the
  // nine rows (x - 1 .. x + 1) of the 3x3x3 block each read as one 4-byte word, whose three
  // object bits (bit 0 of bytes 0, 1, 2) one multiplication gathers into bits 14..16.
  std::array<std::ptrdiff_t, 9> row_offset{};
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 3; ++y) row_offset[y + 3 * z] = offset[kBit(0, y, z)];
  auto neighbourhood_mask = [&row_offset](const uint8_t* c) {
    uint32_t m = 0;
    for (int r = 0; r < 9; ++r) {
      uint32_t w;
      std::memcpy(&w, c + row_offset[r], 4);
      m |= (((w & 0x010101u) * 0x4081u) >> 14 & 7u) << (3 * r);
    }
    return m & ~(1u << 13);
  };
  // Bits of the six face neighbours that are background.
  const int face_bits[6] = {kBit(1, 1, 0), kBit(1, 0, 1), kBit(0, 1, 1), kBit(1, 1, 2), kBit(1, 2, 1), kBit(2, 1, 1)};
  auto face_free = [&offset, &face_bits](const uint8_t* c) {
    uint32_t m = 0;
    for (int f = 0; f < 6; ++f) m |= uint32_t(~c[offset[face_bits[f]]] & kObject) << face_bits[f];
    return m;
  };

  // Initial border list, in increasing index order (found first, then flagged: the search
  // reads the neighbours' cells while no thread writes any).
  std::vector<int64_t> border = gather_in_order<int64_t>(
      std::size_t(pz - 2), 1, [&](std::size_t k0, std::size_t k1, std::vector<int64_t>& out) {
        for (int k = int(k0) + 1; k < int(k1) + 1; ++k)
          for (int j = 1; j < py - 1; ++j) {
            const int64_t row = (int64_t(k) * py + j) * px;
            for (int i = 1; i < px - 1; ++i) {
              const int64_t idx = row + i;
              if (!(cell[idx] & kObject)) continue;
              for (std::ptrdiff_t f : face6)
                if (!(cell[idx + f] & kObject)) {
                  out.push_back(idx);
                  break;
                }
            }
          }
      });
  for (int64_t idx : border) cell[idx] |= kListed;

  const auto& dirs = directions();
  std::vector<int64_t> marked;
  std::vector<uint8_t> hit;  // per border voxel: matched a template of this subiteration
  std::size_t deleted_total = 0;
  for (int pass = 0; pass < options.max_passes; ++pass) {
    std::size_t deleted_pass = 0;
    for (int d = 0; d < 8; ++d) {
      const Direction& dir = dirs[d];
      const Template* tb = dir.templates.data();
      const std::size_t nt = dir.templates.size();
      // Every border voxel is tested against the same image (nothing changes until all are
      // marked): the tests run in parallel, each writing its own flag, and the marked voxels
      // are collected in border order, as one by one.
      hit.assign(border.size(), 0);
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, border.size(), 8192),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          progress.check_cancel();
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                            const uint8_t* c = cell.data() + border[i];
                            // Quick reject: no required-white face neighbour of this direction is background.
                            if (!(face_free(c) & dir.face_white)) continue;
                            // ... or one that every template needs white is an object voxel.
                            bool blocked = false;
                            for (uint32_t w = dir.all_white; w && !blocked; w &= w - 1)
                              blocked = (c[offset[__builtin_ctz(w)]] & kObject) != 0;
                            if (blocked) continue;
                            const uint32_t mask = neighbourhood_mask(c);
                            for (std::size_t t = 0; t < nt; ++t) {
                              const Template& tp = tb[t];
                              if ((mask & tp.black) == tp.black && (mask & tp.white) == 0 &&
                                  (tp.x == 0 || (mask & tp.x) != 0)) {
                                hit[i] = 1;
                                break;
                              }
                            }
                          }
                        });
      // The marked voxels leave the border list (the rest keeps its order) ...
      marked.clear();
      std::size_t kept = 0;
      for (std::size_t i = 0; i < border.size(); ++i) {
        if (hit[i]) marked.push_back(border[i]);
        else border[kept++] = border[i];
      }
      border.resize(kept);
      if (marked.empty()) continue;
      // ... are deleted together, and their object 6-neighbours not listed yet join it.
      for (int64_t idx : marked) cell[idx] = 0;
      for (int64_t idx : marked)
        for (std::ptrdiff_t f : face6) {
          const int64_t q = idx + f;
          if ((cell[q] & kObject) && !(cell[q] & kListed)) {
            cell[q] |= kListed;
            border.push_back(q);
          }
        }
      deleted_pass += marked.size();
    }
    result.passes = pass + 1;
    deleted_total += deleted_pass;
    progress.update("thin", total ? std::min(0.99, double(deleted_total) / double(total)) : 1.0);
    if (deleted_pass == 0) break;
  }

  // Final clean-up (an addition to PK8): the directional templates stop on some redundant
  // voxels -- corner "bumps" of a curve and small clumps at joints -- that are simple points
  // (the random-volume test finds them in almost every volume). Deleting simple non-end voxels
  // one at a time preserves topology by definition, keeps every end point (exactly one
  // 26-neighbour), and leaves a curve that is one voxel wide. Scan order is the linear index
  // order, so the result is deterministic.
  {
    std::vector<int64_t> sv;  // every remaining voxel, in increasing index order
    for (int64_t idx : border)
      if (cell[idx] & kObject) sv.push_back(idx);
    // Voxels without a background 6-neighbour are not in the border list; they are rare in a
    // converged skeleton, but find them: object voxels 26-adjacent to a listed one.
    const std::size_t listed = sv.size();
    for (std::size_t s = 0; s < listed; ++s)
      for (int b = 0; b < 27; ++b) {
        const int64_t q = sv[s] + offset[b];
        if ((cell[q] & kObject) && !(cell[q] & kListed)) {
          cell[q] |= kListed;
          sv.push_back(q);
        }
      }
    std::sort(sv.begin(), sv.end());
    // Rounds over a sorted worklist; a deletion re-queues the remaining 26-neighbours.
    std::vector<int64_t> next;
    while (!sv.empty()) {
      progress.check_cancel();
      next.clear();
      for (int64_t idx : sv) {
        if (!(cell[idx] & kObject)) continue;
        const uint32_t mask = neighbourhood_mask(cell.data() + idx);
        if (__builtin_popcount(mask) == 1 || !is_simple_mask(mask)) continue;
        cell[idx] = 0;
        for (int b = 0; b < 27; ++b) {
          const int64_t q = idx + offset[b];
          if (cell[q] & kObject) next.push_back(q);
        }
      }
      std::sort(next.begin(), next.end());
      next.erase(std::unique(next.begin(), next.end()), next.end());
      sv.swap(next);
    }
  }

  result.skeleton_voxels = gather_in_order<Voxel>(
      std::size_t(g.dims[2]), 1, [&](std::size_t k0, std::size_t k1, std::vector<Voxel>& out) {
        for (int k = int(k0); k < int(k1); ++k)
          for (int j = 0; j < g.dims[1]; ++j) {
            const uint8_t* src = cell.data() + (std::size_t(k + 1) * py + (j + 1)) * px + 1;
            for (int i = 0; i < g.dims[0]; ++i)
              if (src[i] & kObject) {
                result.skeleton.cells[g.index(i, j, k)] = 1;
                out.push_back({i, j, k});
              }
          }
      });
  progress.update("thin", 1.0);
  return result;
}

}  // namespace skelform
