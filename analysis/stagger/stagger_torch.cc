// libtorch's only translation unit, built as a module of its own
// (libtubescope_stagger_torch.so, opened when a network is first needed; stagger_backend.h).
// It links libtorch alone: failures are std::runtime_error, which stagger_net.cc turns into
// TubeScope's errors.
#include "analysis/stagger/internal/stagger_backend.h"

#include <torch/torch.h>

#include <mutex>
#include <stdexcept>
#include <string>

#include <fmt/core.h>

namespace tubescope {
namespace {

using torch::indexing::Slice;

// pts (B, N, C) at idx (B, ...) -> (B, ..., C).
torch::Tensor Gather(const torch::Tensor& pts, const torch::Tensor& idx) {
  const int64_t b = pts.size(0);
  const torch::Tensor flat = idx.reshape({b, -1});
  const torch::Tensor batch = torch::arange(b, flat.options()).view({b, 1}).expand_as(flat);
  std::vector<int64_t> shape = idx.sizes().vec();
  shape.push_back(pts.size(2));
  return pts.index({batch, flat}).reshape(shape);
}

// Farthest point sampling (B, N, 3) -> indices (B, S), starting at each cloud's first point.
torch::Tensor FarthestPoints(const torch::Tensor& xyz, int64_t s) {
  torch::NoGradGuard no_grad;
  const int64_t b = xyz.size(0), n = xyz.size(1);
  torch::Tensor idx = torch::zeros({b, s}, torch::kLong);
  torch::Tensor dist = torch::full({b, n}, 1e10, xyz.options());
  torch::Tensor farthest = torch::zeros({b}, torch::kLong);
  const torch::Tensor batch = torch::arange(b, torch::kLong);
  for (int64_t i = 0; i < s; ++i) {
    idx.index_put_({Slice(), i}, farthest);
    const torch::Tensor centre = xyz.index({batch, farthest}).unsqueeze(1);
    dist = torch::minimum(dist, (xyz - centre).pow(2).sum(-1));
    farthest = dist.argmax(-1);
  }
  return idx;
}

// The k nearest points of each centroid within `radius` (B, S, K); places beyond the radius
// repeat the nearest (the centroid itself), as PointNet++'s ball query does.
torch::Tensor BallQuery(const torch::Tensor& centres, const torch::Tensor& xyz, double radius,
                        int64_t k) {
  torch::NoGradGuard no_grad;
  const torch::Tensor d = torch::cdist(centres, xyz);
  auto [value, idx] = d.topk(std::min<int64_t>(k, xyz.size(1)), -1, false, true);
  const torch::Tensor first = idx.index({"...", Slice(0, 1)}).expand_as(idx);
  return torch::where(value > radius, first, idx);
}

// A shared MLP on the last dimension of (..., C) tensors: Linear, batch normalization over every
// row of the batch (PointNet++'s BatchNorm2d of its 1x1 convolutions), ReLU. The head
// (`head`: one row per frame) has no normalization (over a batch of 8-24 rows its running
// statistics differed from the batch's: a fixed batch fitted to 0.0000 loss in training mode
// erred by 0.27 mm in evaluation mode) and its last layer is Linear alone.
struct PointMlpImpl : torch::nn::Module {
  explicit PointMlpImpl(const std::vector<int64_t>& widths, bool head = false) {
    for (std::size_t i = 0; i + 1 < widths.size(); ++i) {
      linear.push_back(
          register_module(fmt::format("linear{}", i), torch::nn::Linear(widths[i], widths[i + 1])));
      norm.push_back(
          head ? nullptr
               : register_module(fmt::format("norm{}", i), torch::nn::BatchNorm1d(widths[i + 1])));
      relu.push_back(!head || i + 2 < widths.size());
    }
  }
  torch::Tensor forward(torch::Tensor x) {
    for (std::size_t i = 0; i < linear.size(); ++i) {
      x = linear[i]->forward(x);
      if (norm[i]) {
        const auto shape = x.sizes().vec();
        x = norm[i]->forward(x.reshape({-1, shape.back()})).reshape(shape);
      }
      if (relu[i]) x = torch::relu(x);
    }
    return x;
  }
  std::vector<bool> relu;
  std::vector<torch::nn::Linear> linear;
  std::vector<torch::nn::BatchNorm1d> norm;
};
TORCH_MODULE(PointMlp);

struct SetAbstractionImpl : torch::nn::Module {
  SetAbstractionImpl(int64_t s, double r, int64_t k, std::vector<int64_t> widths)
      : centroids(s), radius(r), neighbours(k) {
    mlp = register_module("mlp", PointMlp(widths));
  }
  // xyz (B, N, 3), features (B, N, C) -> centroids' xyz (B, S, 3), features (B, S, C').
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& xyz,
                                                  const torch::Tensor& features) {
    const torch::Tensor centre = Gather(xyz, FarthestPoints(xyz, centroids));
    const torch::Tensor idx = BallQuery(centre, xyz, radius, neighbours);
    const torch::Tensor local = (Gather(xyz, idx) - centre.unsqueeze(2)) / radius;
    const torch::Tensor grouped = torch::cat({local, Gather(features, idx)}, -1);
    return {centre, std::get<0>(mlp->forward(grouped).max(2))};
  }
  int64_t centroids;
  double radius;
  int64_t neighbours;
  PointMlp mlp{nullptr};
};
TORCH_MODULE(SetAbstraction);

struct NetImpl : torch::nn::Module {
  explicit NetImpl(const StaggerNetConfig& c) {
    const int64_t w = c.width;
    sa1 = register_module(
        "sa1", SetAbstraction(c.centroids1, c.radius1, c.neighbours,
                              std::vector<int64_t>{3 + kStaggerFeatures, w / 2, w / 2, w}));
    sa2 = register_module("sa2", SetAbstraction(c.centroids2, c.radius2, c.neighbours,
                                                std::vector<int64_t>{3 + w, w, w, 2 * w}));
    global = register_module("sa3", PointMlp(std::vector<int64_t>{3 + 2 * w, 2 * w, 4 * w}));
    head = register_module("head", PointMlp(std::vector<int64_t>{8 * w, 2 * w, w, 2}, true));
  }
  torch::Tensor forward(const torch::Tensor& xyz, const torch::Tensor& features) {
    auto [x1, f1] = sa1->forward(xyz, features);
    auto [x2, f2] = sa2->forward(x1, f1);
    const torch::Tensor g = global->forward(torch::cat({x2, f2}, -1));  // (B, S2, 4w)
    const torch::Tensor pooled = torch::cat({std::get<0>(g.max(1)), g.mean(1)}, -1);
    return head->forward(pooled);
  }
  SetAbstraction sa1{nullptr}, sa2{nullptr};
  PointMlp global{nullptr}, head{nullptr};
};
TORCH_MODULE(Net);

std::pair<torch::Tensor, torch::Tensor> Stack(const std::vector<StaggerNetInput>& batch) {
  const int64_t b = static_cast<int64_t>(batch.size()), n = batch.at(0).points;
  torch::Tensor xyz = torch::empty({b, n, 3}), feat = torch::empty({b, n, kStaggerFeatures});
  for (int64_t i = 0; i < b; ++i) {
    if (batch[i].points != n) {
      throw std::runtime_error("stagger network: inputs of one batch differ in size");
    }
    std::copy(batch[i].xyz.begin(), batch[i].xyz.end(), xyz[i].data_ptr<float>());
    std::copy(batch[i].features.begin(), batch[i].features.end(), feat[i].data_ptr<float>());
  }
  return {xyz, feat};
}

torch::Tensor ConfigTensor(const StaggerNetConfig& c) {
  return torch::tensor(
      {static_cast<double>(c.points_per_pair), double(c.centroids1), double(c.centroids2),
       c.radius1, c.radius2, double(c.neighbours), double(c.width)},
      torch::kDouble);
}

StaggerNetConfig ConfigFrom(const torch::Tensor& t) {
  StaggerNetConfig c;
  const auto v = t.accessor<double, 1>();
  c.points_per_pair = static_cast<int>(v[0]);
  c.centroids1 = static_cast<int>(v[1]);
  c.centroids2 = static_cast<int>(v[2]);
  c.radius1 = v[3];
  c.radius2 = v[4];
  c.neighbours = static_cast<int>(v[5]);
  c.width = static_cast<int>(v[6]);
  return c;
}

constexpr const char* kMagic = "tubescope-stagger-pointnet2-v1";

class TorchNet final : public StaggerNet::Impl {
 public:
  explicit TorchNet(const StaggerNetConfig& c) : net_(c) {}

  void SaveTo(const std::filesystem::path& file, const StaggerNetConfig& config) const override {
    torch::serialize::OutputArchive archive;
    net_->save(archive);
    const std::string magic = kMagic;
    archive.write("magic", torch::from_blob(const_cast<char*>(magic.data()),
                                            {static_cast<int64_t>(magic.size())}, torch::kChar)
                               .clone());
    archive.write("config", ConfigTensor(config));
    archive.save_to(file.string());
  }

  std::size_t Parameters() const override {
    std::size_t n = 0;
    for (const torch::Tensor& p : net_->parameters()) n += static_cast<std::size_t>(p.numel());
    return n;
  }

  std::vector<Eigen::Vector2d> Predict(const std::vector<StaggerNetInput>& batch) override {
    if (batch.empty()) return {};
    torch::NoGradGuard no_grad;
    auto [xyz, feat] = Stack(batch);
    const std::lock_guard lock(mutex_);
    net_->eval();
    const torch::Tensor out = net_->forward(xyz, feat).to(torch::kDouble);
    const auto a = out.accessor<double, 2>();
    std::vector<Eigen::Vector2d> shifts;
    for (int64_t i = 0; i < out.size(0); ++i)
      shifts.emplace_back(a[i][0] * kShiftScaleMm, a[i][1] * kShiftScaleMm);
    return shifts;
  }

  double TrainStep(const std::vector<StaggerNetInput>& batch,
                   const std::vector<Eigen::Vector2d>& shifts, double learning_rate) override {
    if (!adam_) {
      adam_ = std::make_unique<torch::optim::Adam>(net_->parameters(),
                                                   torch::optim::AdamOptions(learning_rate));
    }
    for (auto& group : adam_->param_groups())
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(learning_rate);
    auto [xyz, feat] = Stack(batch);
    torch::Tensor target = torch::empty({static_cast<int64_t>(shifts.size()), 2});
    for (std::size_t i = 0; i < shifts.size(); ++i) {
      target[static_cast<int64_t>(i)][0] = shifts[i].x() / kShiftScaleMm;
      target[static_cast<int64_t>(i)][1] = shifts[i].y() / kShiftScaleMm;
    }
    const std::lock_guard lock(mutex_);
    net_->train();
    adam_->zero_grad();
    const torch::Tensor d = (net_->forward(xyz, feat) - target).abs();
    constexpr double delta = 0.5;  // 2 mm: quadratic below, linear above
    const torch::Tensor loss = torch::where(d < delta, 0.5 * d * d / delta, d - 0.5 * delta).mean();
    loss.backward();
    adam_->step();
    return loss.item<double>();
  }

  Net& net() { return net_; }

 private:
  Net net_;
  std::mutex mutex_;  // Predict in eval mode (batch norm's running statistics), TrainStep in train
  std::unique_ptr<torch::optim::Adam> adam_;
};

std::unique_ptr<StaggerNet::Impl> Create(const StaggerNetConfig& config, unsigned seed) {
  torch::manual_seed(seed);
  return std::make_unique<TorchNet>(config);
}

std::unique_ptr<StaggerNet::Impl> Load(const std::filesystem::path& file,
                                       StaggerNetConfig& config) {
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(file.string());
    torch::Tensor magic, stored;
    if (!archive.try_read("magic", magic) || !archive.try_read("config", stored) ||
        std::string(static_cast<const char*>(magic.data_ptr()), magic.numel()) != kMagic) {
      throw std::runtime_error(
          fmt::format("{}: not a TubeScope stagger model ({} expected)", file.string(), kMagic));
    }
    config = ConfigFrom(stored);
    auto impl = std::make_unique<TorchNet>(config);
    impl->net()->load(archive);
    return impl;
  } catch (const c10::Error& e) {
    throw std::runtime_error(fmt::format("{}: cannot read the stagger model: {}", file.string(),
                                         e.what_without_backtrace()));
  }
}

void SetThreads(int threads) { torch::set_num_threads(std::max(1, threads)); }

constexpr StaggerBackend kBackend{&Create, &Load, &SetThreads};

}  // namespace
}  // namespace tubescope

extern "C" const tubescope::StaggerBackend* tubescope_stagger_backend() {
  return &tubescope::kBackend;
}
