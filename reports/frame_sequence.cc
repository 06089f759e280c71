#include "reports/frame_sequence.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "core/util/subprocess.h"
#include "reports/deformation_render.h"
#include "reports/radial_map_render.h"

namespace tubescope {
namespace fs = std::filesystem;
namespace {

double Percentile99Abs(const TriangleMesh& mesh) {
  std::vector<float> a;
  a.reserve(mesh.deviation_mm.size());
  for (float d : mesh.deviation_mm) {
    if (std::isfinite(d)) a.push_back(std::abs(d));
  }
  if (a.empty()) return 0.;
  const std::size_t k = a.size() * 99 / 100;
  std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(k), a.end());
  return a[k];
}

// ffmpeg's output into `out` (atomically). Throws Error when ffmpeg fails.
void Ffmpeg(const fs::path& ffmpeg, const fs::path& dir, double fps, const fs::path& out,
            const std::vector<std::string>& encode) {
  WriteAtomically(out, [&](const fs::path& tmp) {
    std::vector<std::string> argv = {ffmpeg.string(),
                                     "-y",
                                     "-loglevel",
                                     "error",
                                     "-framerate",
                                     fmt::format("{:g}", fps),
                                     "-pattern_type",
                                     "glob",
                                     "-i",
                                     (dir / "frame_*.png").string()};
    argv.insert(argv.end(), encode.begin(), encode.end());
    argv.push_back(tmp.string());
    const fs::path log = dir / "ffmpeg.log";
    const int rc = RunProgram(argv, {}, log);
    if (rc != 0) {
      throw Error(fmt::format("ffmpeg exited with status {} making {} (see {})", rc,
                              out.filename().string(), log.string()));
    }
  });
}

}  // namespace

void SequenceOptions::Check() const {
  options::ExpectInRange("view_size", view_size, 64, 8192);
  options::ExpectNonNegative("range_mm", range_mm);
  options::ExpectPositive("fps", fps);
}

SequenceResult RenderSequence(const FrameMeshes& meshes, const SequenceOptions& o,
                              const fs::path& dir, const ProgressCallback& progress) {
  o.Check();
  SequenceResult result;
  if (meshes.empty()) throw Error("no processed frame has a mesh: nothing to render");
  fs::create_directories(dir);
  result.range_mm = o.range_mm;
  if (result.range_mm <= 0.) {
    result.range_mm = std::max(1., Percentile99Abs(meshes.Load(meshes.frames().size() - 1)));
  }
  const std::size_t n = meshes.frames().size();
  for (std::size_t i = 0; i < n; ++i) {
    const FrameMeshRef& f = meshes.frames()[i];
    TriangleMesh mesh;
    try {
      mesh = meshes.Load(i);
    } catch (const std::exception& e) {
      log::Warn("frame {}: not in the sequence: {}", f.frame, e.what());
      continue;
    }
    DeformationRenderOptions ro;
    ro.width = ro.height = o.view_size;
    ro.range_mm = result.range_mm;
    ro.sections_mm = o.sections_mm;
    ro.caption = fmt::format("frame {}  t = {:g} s", f.frame, f.timestamp_s);
    cv::Mat sheet;
    cv::hconcat(RenderDeformationView(mesh, View::kFront, ro),
                RenderDeformationView(mesh, View::kOblique, ro), sheet);
    const fs::path png = dir / fmt::format("frame_{:06d}.png", f.frame);
    WritePng(png, sheet);
    result.pngs.push_back(png);
    Report(progress, {"sequence", i + 1, n, fmt::format("frame {}", f.frame)});
  }
  if (!o.animate) {
    result.animation_note = "animation not requested";
    return result;
  }
  const auto ffmpeg = FindOnPath("ffmpeg");
  if (!ffmpeg) {
    result.animation_note = "no ffmpeg on the PATH (apt-get install ffmpeg): PNG sequence only";
    return result;
  }
  if (result.pngs.empty()) {
    result.animation_note = "no frame rendered";
    return result;
  }
  result.gif = dir / "deformation.gif";
  Ffmpeg(*ffmpeg, dir, o.fps, result.gif,
         {"-vf", "scale=iw/2:-1:flags=lanczos,split[a][b];[a]palettegen[p];[b][p]paletteuse"});
  result.mp4 = dir / "deformation.mp4";
  Ffmpeg(*ffmpeg, dir, o.fps, result.mp4,
         {"-c:v", "libx264", "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"});
  result.animation_note =
      fmt::format("GIF and MP4 by {} at {:g} frames/s", ffmpeg->string(), o.fps);
  return result;
}

}  // namespace tubescope
