// Dense voxel grid with its placement in world space. Layout: x fastest, then y, then z
// (linear index = i + nx * (j + ny * k)). Voxel (i, j, k) is centred at
// origin + voxel_size * (i, j, k).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

namespace skelform {

using Voxel = std::array<int, 3>;

struct GridGeometry {
  std::array<int, 3> dims{0, 0, 0};
  std::array<double, 3> origin{0.0, 0.0, 0.0};  // world position of voxel (0,0,0)'s centre
  double voxel_size = 1.0;

  std::size_t size() const { return std::size_t(dims[0]) * dims[1] * dims[2]; }
  bool contains(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < dims[0] && j < dims[1] && k < dims[2];
  }
  std::size_t index(int i, int j, int k) const {
    return std::size_t(i) + std::size_t(dims[0]) * (j + std::size_t(dims[1]) * k);
  }
  std::size_t index(const Voxel& v) const { return index(v[0], v[1], v[2]); }
  Voxel voxel(std::size_t idx) const {
    int i = int(idx % dims[0]);
    std::size_t r = idx / dims[0];
    return {i, int(r % dims[1]), int(r / dims[1])};
  }
  std::array<double, 3> world(const Voxel& v) const {
    return {origin[0] + voxel_size * v[0], origin[1] + voxel_size * v[1], origin[2] + voxel_size * v[2]};
  }
};

// Asks the kernel to back [data, data + bytes) with huge pages where it can (Linux, before the
// memory is first touched; a hint, ignored elsewhere): a grid-sized buffer then costs a few
// page faults instead of one per 4 KB page, which on a virtual machine cost more than filling it.
void advise_huge_pages(void* data, std::size_t bytes);

// A grid-sized buffer of n copies of `value`, allocated with advise_huge_pages.
template <typename T>
std::vector<T> grid_buffer(std::size_t n, const T& value) {
  std::vector<T> out;
  out.reserve(n);
  advise_huge_pages(out.data(), n * sizeof(T));
  out.assign(n, value);
  return out;
}

// Binary occupancy (1 = object voxel). Out-of-range reads are background.
struct VoxelGrid {
  GridGeometry geometry;
  std::vector<uint8_t> cells;

  VoxelGrid() = default;
  explicit VoxelGrid(const GridGeometry& g) : geometry(g), cells(grid_buffer<uint8_t>(g.size(), 0)) {}

  bool at(int i, int j, int k) const { return geometry.contains(i, j, k) && cells[geometry.index(i, j, k)] != 0; }
  bool at(const Voxel& v) const { return at(v[0], v[1], v[2]); }
  void set(const Voxel& v, bool on) { cells[geometry.index(v)] = on ? 1 : 0; }
  std::size_t count() const;
  // Object voxels in increasing linear index order (deterministic).
  std::vector<Voxel> object_voxels() const;
};

// f(c, v) for every cell of the grid in linear order: its index c and its voxel v, counted
// along instead of divided out of c (the sweeps over a 256^3 grid pay for a division per cell).
template <typename F>
void for_each_cell(const GridGeometry& g, F&& f) {
  std::size_t c = 0;
  for (int z = 0; z < g.dims[2]; ++z)
    for (int y = 0; y < g.dims[1]; ++y)
      for (int x = 0; x < g.dims[0]; ++x, ++c) f(c, Voxel{x, y, z});
}

// f(row, y, z, x0, x1) for every row (y, z) of `grid` with z in [z_begin, z_end) that holds an
// object cell, in linear order: the linear index of its cell (0, y, z) and the x of its first
// and last object cells. Rows are mostly background: both ends are skipped eight cells at a
// time (one 8-byte load), so a sweep costs an eighth of the grid plus the object's rows. The
// sweeps that skip the background (for_each_object_cell, ObjectVoxels) all go through it.
template <typename F>
void for_each_object_row(const VoxelGrid& grid, int z_begin, int z_end, F&& f) {
  const GridGeometry& g = grid.geometry;
  const int nx = g.dims[0];
  for (int z = z_begin; z < z_end; ++z)
    for (int y = 0; y < g.dims[1]; ++y) {
      const std::size_t row = g.index(0, y, z);
      const uint8_t* p = grid.cells.data() + row;
      uint64_t w;
      int x0 = 0;
      for (; x0 + 8 <= nx; x0 += 8) {
        std::memcpy(&w, p + x0, 8);
        if (w) break;
      }
      while (x0 < nx && !p[x0]) ++x0;
      if (x0 == nx) continue;
      int end = nx;  // one past the last object cell; p[x0] is one, so the search stops there
      for (; end - 8 > x0; end -= 8) {
        std::memcpy(&w, p + end - 8, 8);
        if (w) break;
      }
      while (!p[end - 1]) --end;
      f(row, y, z, x0, end - 1);
    }
}

// f(c, v) for every object cell of `grid` whose z lies in [z_begin, z_end), in linear order.
template <typename F>
void for_each_object_cell(const VoxelGrid& grid, int z_begin, int z_end, F&& f) {
  for_each_object_row(grid, z_begin, z_end, [&](std::size_t row, int y, int z, int x0, int x1) {
    const uint8_t* p = grid.cells.data() + row;
    for (int x = x0; x <= x1; ++x)
      if (p[x]) f(row + x, Voxel{x, y, z});
  });
}

template <typename F>
void for_each_object_cell(const VoxelGrid& grid, F&& f) {
  for_each_object_cell(grid, 0, grid.geometry.dims[2], std::forward<F>(f));
}

// The object voxels of a grid in increasing linear order, with their linear indices and whether
// each is a surface voxel (is_surface_voxel). Sweeps that visit these instead of every cell cost
// what the object costs: at 256^3 a model's object is some 4-20% of its grid. Built from a grid
// only, so its voxels always lie in a grid of dims().
class ObjectVoxels {
 public:
  ObjectVoxels() = default;
  explicit ObjectVoxels(const VoxelGrid& grid);

  std::size_t size() const { return voxels_.size(); }
  const std::array<int, 3>& dims() const { return dims_; }  // of the grid listed
  const std::vector<Voxel>& voxels() const { return voxels_; }
  const std::vector<std::size_t>& cells() const { return cells_; }  // linear index of each voxel
  const std::vector<uint8_t>& surface() const { return surface_; }  // 1 where a surface voxel

 private:
  std::array<int, 3> dims_{0, 0, 0};
  std::vector<Voxel> voxels_;
  std::vector<std::size_t> cells_;
  std::vector<uint8_t> surface_;
};

// The 26 neighbour offsets in a fixed order (z-major, then y, then x), excluding (0,0,0).
const std::array<Voxel, 26>& neighbour_offsets_26();

// Surface voxel (§4.3.2): an object voxel with at least one background voxel among its 26
// neighbours.
bool is_surface_voxel(const VoxelGrid& grid, const Voxel& v);

// The same test for the cell at linear index c (= grid.geometry.index(v)), with linear offsets
// away from the grid's outer layer: the hot test of the stages that sweep the whole grid.
inline bool is_surface_cell(const VoxelGrid& grid, std::size_t c, const Voxel& v) {
  const GridGeometry& g = grid.geometry;
  if (!grid.cells[c]) return false;
  if (v[0] <= 0 || v[1] <= 0 || v[2] <= 0 || v[0] >= g.dims[0] - 1 || v[1] >= g.dims[1] - 1 || v[2] >= g.dims[2] - 1)
    return is_surface_voxel(grid, v);
  const std::ptrdiff_t sy = g.dims[0], sz = std::ptrdiff_t(g.dims[0]) * g.dims[1];
  const uint8_t* p = grid.cells.data() + c;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (!p[dz * sz + dy * sy + dx]) return true;
  return false;
}

}  // namespace skelform
