// What the libtorch module (analysis/stagger/stagger_torch.cc, built as
// libtubescope_stagger_torch.so) gives the rest of TubeScope: the network's implementation behind
// StaggerNet, made and read by functions the module exports. The module is opened (dlopen) the
// first time a network is made or read, so that the processes that never use the learned stagger
// (every command but `process --stagger learned|both` and `train-stagger`) do not load libtorch at
// all (it cost ~1 s and ~130 MiB at every start). No torch and no TubeScope library in here: the
// module links libtorch alone and reports failures as std::runtime_error.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <memory>
#include <vector>

#include "analysis/stagger/stagger_net.h"

namespace tubescope {

struct StaggerNet::Impl {
  virtual ~Impl() = default;
  // Writes the model to `file` as it is (StaggerNet::Save makes it atomic).
  virtual void SaveTo(const std::filesystem::path& file, const StaggerNetConfig& config) const = 0;
  virtual std::size_t Parameters() const = 0;
  virtual std::vector<Eigen::Vector2d> Predict(const std::vector<StaggerNetInput>& batch) = 0;
  virtual double TrainStep(const std::vector<StaggerNetInput>& batch,
                           const std::vector<Eigen::Vector2d>& shifts, double learning_rate) = 0;
};

struct StaggerBackend {
  std::unique_ptr<StaggerNet::Impl> (*create)(const StaggerNetConfig& config, unsigned seed);
  // Reads `file` (which exists) and its config; throws std::runtime_error naming the file.
  std::unique_ptr<StaggerNet::Impl> (*load)(const std::filesystem::path& file,
                                            StaggerNetConfig& config);
  void (*set_threads)(int threads);
};

}  // namespace tubescope

// The module's one exported symbol.
extern "C" const tubescope::StaggerBackend* tubescope_stagger_backend();
