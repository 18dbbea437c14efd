#include "skelform/voxel/voxel_grid.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace skelform {

std::size_t VoxelGrid::count() const {
  std::size_t n = 0;
  for (uint8_t c : cells) n += c != 0;
  return n;
}

std::vector<Voxel> VoxelGrid::object_voxels() const {
  std::vector<Voxel> out;
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (cells[i]) out.push_back(geometry.voxel(i));
  return out;
}

void advise_huge_pages(void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (data && end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

ObjectVoxels::ObjectVoxels(const VoxelGrid& grid) : dims_(grid.geometry.dims) {
  const int nx = dims_[0], ny = dims_[1], nz = dims_[2];
  const std::size_t sy = std::size_t(nx), sz = std::size_t(nx) * std::size_t(ny);
  const uint8_t* cells = grid.cells.data();
  // The rows holding object voxels and how many there are, so that the lists are allocated
  // once (growing them copied each twice over at 256^3).
  struct Row {
    std::size_t row;
    int y, z, x0, x1;
  };
  std::vector<Row> rows;
  std::size_t n = 0;
  for_each_object_row(grid, 0, nz, [&](std::size_t row, int y, int z, int x0, int x1) {
    rows.push_back({row, y, z, x0, x1});
    for (int x = x0; x <= x1; ++x) n += cells[row + std::size_t(x)] != 0;
  });
  voxels_.reserve(n);
  cells_.reserve(n);
  surface_.reserve(n);
  // Per row: the smallest cell over the 3 x 3 rows round it, cell by cell; a voxel away from the
  // grid's outer layer is interior when that minimum is non-zero at x - 1, x and x + 1 (all 27
  // cells of its block are object voxels).
  std::vector<uint8_t> block(std::size_t(nx), 0);
  for (const auto& [row, y, z, x, last] : rows) {
    const uint8_t* r = cells + row;
    const bool border_row = y == 0 || z == 0 || y == ny - 1 || z == nz - 1;
    if (!border_row) {  // the minimum over x - 1 .. last + 1 (within the row): all the test reads
      const int from = std::max(0, x - 1), to = std::min(nx - 1, last + 1);
      const std::size_t span = std::size_t(to - from + 1);
      uint8_t* b = block.data() + from;
      std::memcpy(b, r + from, span);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy) {
          if (!dz && !dy) continue;
          const uint8_t* o =
              r + from + std::ptrdiff_t(dy) * std::ptrdiff_t(sy) + std::ptrdiff_t(dz) * std::ptrdiff_t(sz);
          for (std::size_t i = 0; i < span; ++i) b[i] = std::min(b[i], o[i]);
        }
    }
    for (int i = x; i <= last; ++i) {
      if (!r[i]) continue;
      const bool interior = !border_row && i > 0 && i < nx - 1 && block[std::size_t(i) - 1] &&
                            block[std::size_t(i)] && block[std::size_t(i) + 1];
      voxels_.push_back({i, y, z});
      cells_.push_back(row + std::size_t(i));
      surface_.push_back(interior ? 0 : 1);
    }
  }
}

const std::array<Voxel, 26>& neighbour_offsets_26() {
  static const std::array<Voxel, 26> offsets = [] {
    std::array<Voxel, 26> o{};
    int n = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (dx || dy || dz) o[n++] = {dx, dy, dz};
    return o;
  }();
  return offsets;
}

bool is_surface_voxel(const VoxelGrid& grid, const Voxel& v) {
  if (!grid.at(v)) return false;
  const auto& d = grid.geometry.dims;
  // Away from the grid's outer layer every neighbour is in the grid: the linear-offset test.
  if (v[0] > 0 && v[1] > 0 && v[2] > 0 && v[0] < d[0] - 1 && v[1] < d[1] - 1 && v[2] < d[2] - 1)
    return is_surface_cell(grid, grid.geometry.index(v), v);
  for (const Voxel& o : neighbour_offsets_26())
    if (!grid.at(v[0] + o[0], v[1] + o[1], v[2] + o[2])) return true;
  return false;
}

}  // namespace skelform
