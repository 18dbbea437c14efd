#include "skelform/voxel/voxel_grid.h"

#include <cstdint>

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
