// StaggerNet's side without torch: it opens the libtorch module (stagger_backend.h) the first
// time a network is made or read, and turns the module's failures into TubeScope's errors.
#include "analysis/stagger/stagger_net.h"

#include <dlfcn.h>

#include <cstdlib>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>

#include <fmt/core.h>

#include "analysis/stagger/internal/stagger_backend.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

const StaggerBackend& Backend() {
  static const StaggerBackend* backend = [] {
    // The build's module, or another (an installed layout; tests) named by the environment.
    const char* env = std::getenv("TUBESCOPE_STAGGER_MODULE");
    const char* module = env && *env ? env : TUBESCOPE_STAGGER_MODULE;
    void* handle = dlopen(module, RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const std::string why = dlerror();  // names the module, or the library it lacks
      throw Error(fmt::format(
          "the learned stagger's libtorch module cannot be opened: {}{}", why,
          why.find(module) == std::string::npos ? fmt::format(" (opening {})", module) : ""));
    }
    using Entry = const StaggerBackend* (*)();
    const auto entry = reinterpret_cast<Entry>(dlsym(handle, "tubescope_stagger_backend"));
    if (!entry) throw Error(fmt::format("{}: not the learned stagger's module", module));
    return entry();
  }();
  return *backend;
}

// A module call, its std::runtime_error (the file or the batch named) as our Error.
template <class F>
auto Guarded(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw Error(e.what());
  }
}

}  // namespace

StaggerNet::StaggerNet(const StaggerNetConfig& config, std::unique_ptr<Impl> impl)
    : config_(config), impl_(std::move(impl)) {}
StaggerNet::~StaggerNet() = default;

std::unique_ptr<StaggerNet> StaggerNet::Create(const StaggerNetConfig& config, unsigned seed) {
  return std::unique_ptr<StaggerNet>(new StaggerNet(config, Backend().create(config, seed)));
}

std::unique_ptr<StaggerNet> StaggerNet::Load(const std::filesystem::path& file) {
  if (!std::filesystem::is_regular_file(file)) {
    throw Error(fmt::format("{}: no such stagger model (train one with tubescope train-stagger)",
                            file.string()));
  }
  StaggerNetConfig config;
  auto impl = Guarded([&] { return Backend().load(file, config); });
  return std::unique_ptr<StaggerNet>(new StaggerNet(config, std::move(impl)));
}

std::shared_ptr<const StaggerNet> StaggerNet::Shared(const std::filesystem::path& file) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const StaggerNet>> cache;
  const std::lock_guard lock(mutex);
  const std::string key = std::filesystem::absolute(file).lexically_normal().string();
  auto& slot = cache[key];
  if (!slot) slot = Load(file);
  return slot;
}

void StaggerNet::Save(const std::filesystem::path& file) const {
  WriteAtomically(file, [&](const std::filesystem::path& tmp) {
    Guarded([&] { impl_->SaveTo(tmp, config_); });
  });
}

std::size_t StaggerNet::parameters() const { return impl_->Parameters(); }

std::vector<Eigen::Vector2d> StaggerNet::Predict(const std::vector<StaggerNetInput>& batch) const {
  return Guarded([&] { return impl_->Predict(batch); });
}

double StaggerNet::TrainStep(const std::vector<StaggerNetInput>& batch,
                             const std::vector<Eigen::Vector2d>& shifts, double learning_rate) {
  return Guarded([&] { return impl_->TrainStep(batch, shifts, learning_rate); });
}

void SetTorchThreads(int threads) { Backend().set_threads(threads); }

}  // namespace tubescope
