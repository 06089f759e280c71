// Voxels of a regular grid (cell i, j, k = floor(p / size), the alignment PCL's VoxelGrid
// uses) numbered 0..n-1 in the order first seen: an open-addressing hash (linear probing) of
// the packed cell coordinates. The filters look every stereo point up once and every voxel's
// 26 neighbours once; std::unordered_map made that 50-80 ms a pair.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace tubescope {

class VoxelIndex {
 public:
  // `cell_mm` > 0; `expected` voxels reserve the table (it grows when needed).
  VoxelIndex(double cell_mm, std::size_t expected);

  Eigen::Vector3i Cell(const Eigen::Vector3f& p) const;
  // The voxel's number; a cell not seen before is added.
  int FindOrAdd(const Eigen::Vector3i& cell);
  // -1 when the cell has no voxel.
  int Find(const Eigen::Vector3i& cell) const;
  std::size_t size() const { return cells_.size(); }
  const Eigen::Vector3i& cell(int voxel) const { return cells_[voxel]; }

 private:
  std::size_t Slot(std::uint64_t key) const;
  void Grow();

  float inv_cell_;
  struct Slot_ {
    std::uint64_t key = 0;  // 0 = empty (packed keys are never 0)
    int voxel = -1;
  };
  std::vector<Slot_> slots_;  // key and voxel side by side: one cache line read per probe
  std::vector<Eigen::Vector3i> cells_;
  std::size_t mask_ = 0;
  int shift_ = 0;  // 64 - log2(slots)
};

}  // namespace tubescope
