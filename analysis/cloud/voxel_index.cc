#include "analysis/cloud/voxel_index.h"

#include <bit>
#include <cmath>

namespace tubescope {
namespace {

// 21 bits per axis, biased so the key is never 0: +-1 km of cells at 1 mm.
std::uint64_t Key(const Eigen::Vector3i& c) {
  constexpr std::int64_t kBias = 1 << 20;
  const auto u = [](int v) { return static_cast<std::uint64_t>((v + kBias) & 0x1fffff); };
  return (u(c.x()) << 42) | (u(c.y()) << 21) | u(c.z()) | (std::uint64_t{1} << 63);
}

}  // namespace

VoxelIndex::VoxelIndex(double cell_mm, std::size_t expected)
    : inv_cell_(static_cast<float>(1. / cell_mm)) {
  const std::size_t slots = std::bit_ceil(std::max<std::size_t>(16, 2 * expected));
  slots_.assign(slots, {});
  mask_ = slots - 1;
  shift_ = 64 - std::countr_zero(slots);
  cells_.reserve(expected);
}

Eigen::Vector3i VoxelIndex::Cell(const Eigen::Vector3f& p) const {
  return Eigen::Vector3i(static_cast<int>(std::floor(p.x() * inv_cell_)),
                         static_cast<int>(std::floor(p.y() * inv_cell_)),
                         static_cast<int>(std::floor(p.z() * inv_cell_)));
}

// The (x, y) column is hashed (Fibonacci) and z added, so the cells above and below a cell
// sit in the next slots: the 27-cell neighbourhood test reads 9 places of the table, not 27.
std::size_t VoxelIndex::Slot(std::uint64_t key) const {
  const std::uint64_t column = key >> 21, z = key & 0x1fffff;
  std::size_t s =
      static_cast<std::size_t>(((column * 0x9E3779B97F4A7C15ull) >> shift_) + z) & mask_;
  while (slots_[s].key != 0 && slots_[s].key != key) s = (s + 1) & mask_;
  return s;
}

int VoxelIndex::FindOrAdd(const Eigen::Vector3i& cell) {
  const std::uint64_t key = Key(cell);
  std::size_t s = Slot(key);
  if (slots_[s].key == key) return slots_[s].voxel;
  if (2 * (cells_.size() + 1) > slots_.size()) {
    Grow();
    s = Slot(key);
  }
  slots_[s] = {key, static_cast<int>(cells_.size())};
  cells_.push_back(cell);
  return slots_[s].voxel;
}

int VoxelIndex::Find(const Eigen::Vector3i& cell) const {
  const std::uint64_t key = Key(cell);
  const std::size_t s = Slot(key);
  return slots_[s].key == key ? slots_[s].voxel : -1;
}

void VoxelIndex::Grow() {
  std::vector<Slot_> old(2 * slots_.size());
  slots_.swap(old);
  mask_ = slots_.size() - 1;
  --shift_;
  for (const Slot_& e : old) {
    if (e.key != 0) slots_[Slot(e.key)] = e;
  }
}

}  // namespace tubescope
