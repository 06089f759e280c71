// The PointNet++ stagger network behind an interface with no torch in it: libtorch
// lives in stagger_torch.cc alone (its headers cost ~20 s a translation unit), a module opened
// when the first network is made or read (stagger_backend.h): a process that never uses the
// learned stagger does not load libtorch. A module that cannot be opened is an Error naming it.
//
// Architecture (single-scale grouping, Qi et al. 2017): three set abstraction levels over the
// two pairs' normalized points (learned_stagger.h): farthest point sampling of centroids, a
// ball query of neighbours, a shared MLP on (neighbour - centroid) / radius and the neighbour's
// features, max-pooling; the last level groups everything and pools by max and mean; a head
// of fully connected layers regresses (px, pz) / kShiftScaleMm.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "analysis/stagger/learned_stagger.h"

namespace tubescope {

struct StaggerNetConfig {
  int points_per_pair = 256;
  int centroids1 = 128, centroids2 = 32;
  double radius1 = 0.25, radius2 = 0.6;  // in units of the section radius
  int neighbours = 32;
  int width = 32;  // channels of the first level (the others are multiples)
};

class StaggerNet {
 public:
  struct Impl;  // the module's network (stagger_backend.h)
  ~StaggerNet();
  // A fresh network with random weights (seeded).
  static std::unique_ptr<StaggerNet> Create(const StaggerNetConfig& config, unsigned seed);
  // Throws Error naming the file when it is missing or not a stagger model.
  static std::unique_ptr<StaggerNet> Load(const std::filesystem::path& file);
  // One loaded copy per file for the whole process (frames at once share it).
  static std::shared_ptr<const StaggerNet> Shared(const std::filesystem::path& file);

  void Save(const std::filesystem::path& file) const;  // atomically
  const StaggerNetConfig& config() const { return config_; }
  std::size_t parameters() const;

  // Shift (stagger frame x, z; mm) of each input.
  std::vector<Eigen::Vector2d> Predict(const std::vector<StaggerNetInput>& batch) const;

  // One optimizer step on a batch (Adam, Huber loss on the normalized shift); returns the
  // batch's mean loss. `learning_rate` may change between calls.
  double TrainStep(const std::vector<StaggerNetInput>& batch,
                   const std::vector<Eigen::Vector2d>& shifts, double learning_rate);

 private:
  explicit StaggerNet(const StaggerNetConfig& config, std::unique_ptr<Impl> impl);
  StaggerNetConfig config_;
  std::unique_ptr<Impl> impl_;
};

// torch's intra-op threads (its default here is one).
void SetTorchThreads(int threads);

}  // namespace tubescope
