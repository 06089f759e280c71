// Deformation rendering (VTK offscreen; VTK stays inside deformation_render.cc): a
// frame's mesh coloured by radial deviation with a diverging map centred at 0, a labelled
// scalar bar in mm, the section heights as rings and a caption. Front, left, right and back
// views are orthographic (so heights can be read off), the oblique one is a perspective.
// Needs an X display for VTK's OpenGL window (Xvfb in tests: xvfb-run).
#pragma once

#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

#include "analysis/surface/surface_mesh.h"
#include "core/util/options.h"

namespace tubescope {

enum class View { kFront, kLeft, kRight, kBack, kOblique };
std::string ToString(View v);

struct DeformationRenderOptions {
  int width = 640, height = 640;
  double range_mm = 0.;  // colour map spans ±range; 0 = the 99th percentile of |deviation|
  std::vector<double> sections_mm;
  std::string caption;  // e.g. "frame 11  t = 660 s"

  void Check() const;  // throws OptionError naming the field
};

// `mesh` in the specimen frame (Y up, the cameras on +Z) with deviation_mm set. Returns a BGR
// image. Throws Error when the mesh is empty or has no deviation.
cv::Mat RenderDeformationView(const TriangleMesh& mesh, View view,
                              const DeformationRenderOptions& options = {});
// The five views side by side (front, left, right, back, oblique).
cv::Mat RenderDeformationSheet(const TriangleMesh& mesh,
                               const DeformationRenderOptions& options = {});

}  // namespace tubescope
