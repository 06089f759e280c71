// The whole test as a sequence: one PNG per processed frame (front and oblique views
// of the deformation against the same reference, one fixed colour range for all frames so
// colours compare across frames), and an animated GIF and MP4 made from them by ffmpeg when
// it is on the PATH (Debian's `ffmpeg`; without it the PNGs are the sequence and the result
// says why there is no animation).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/util/options.h"
#include "core/util/progress.h"
#include "reports/frame_meshes.h"

namespace tubescope {

struct SequenceOptions {
  int view_size = 400;   // each of the two views is view_size x view_size
  double range_mm = 0.;  // 0 = the largest |bulge peak| over the frames (at least 1 mm)
  double fps = 4.;       // animation frame rate
  bool animate = true;   // make the GIF / MP4 when ffmpeg is present
  std::vector<double> sections_mm;

  void Check() const;  // throws OptionError naming the field
};

struct SequenceResult {
  std::vector<std::filesystem::path> pngs;  // frame_NNNNNN.png, in frame order
  std::filesystem::path gif, mp4;           // empty when not made
  std::string animation_note;               // why not, or how
  double range_mm = 0.;
};

// Writes into `dir` (created). Frames whose mesh cannot be read are skipped with a warning.
SequenceResult RenderSequence(const FrameMeshes& meshes, const SequenceOptions& options,
                              const std::filesystem::path& dir,
                              const ProgressCallback& progress = {});

}  // namespace tubescope
