// `tubescope view`: an interactive VTK window on a record's processed frames. The
// mesh is coloured by radial deviation from the reference (the first frame's cylinder or the
// nominal diameter), with the scalar bar, section rings and a caption (frame, time, position
// in the sequence). Mouse: rotate (left drag), zoom (wheel / right drag), pan (middle drag);
// a left click without dragging picks a point and shows its height, angle and radial
// deviation. Keys: Right / n next frame, Left / p previous, Home / End first / last,
// f b l r o (front, back, left, right, oblique view), d h a u colour by radial deviation,
// hoop strain, axial strain or radial displacement (the frame's field, where it has one),
// q or Escape quits. A slider at the
// bottom steps through the frames. VTK stays inside viewer.cc.
#pragma once

#include <opencv2/core/mat.hpp>

#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "core/util/options.h"
#include "reports/frame_meshes.h"
#include "reports/mesh_values.h"

namespace tubescope {

struct ViewerOptions {
  int width = 1100, height = 850;
  double range_mm = 0.;  // colour range, the same for every frame; 0 = from the last frame
  std::vector<double> sections_mm;
  MeshQuantity quantity = MeshQuantity::kDeviation;  // what the mesh is coloured by first

  void Check() const;  // throws OptionError naming the field
};

struct ViewerPick {
  bool hit = false;
  double height_mm = 0., angle_deg = 0., deviation_mm = 0.;  // reference specimen frame
  double value = 0.;  // the coloured quantity there (NaN: not measured)
};

class Viewer {
 public:
  // Opens the window (needs an X display) showing meshes.frames()[start]; `field_files`: the
  // frames' field files (frame -> file, FieldFrames) for the field colourings. Throws Error
  // when there is no frame to show or no display.
  Viewer(const FrameMeshes& meshes, std::size_t start, const ViewerOptions& options = {},
         std::map<int, std::filesystem::path> field_files = {});
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  std::size_t current() const;  // index into meshes.frames()
  MeshQuantity quantity() const;
  // Delivers a key press through the window's interactor, as a user's key would arrive
  // (e.g. "Right", "n", "End", "q"); returns false when the key asked to quit.
  bool PressKey(const std::string& keysym);
  // A left click at window pixel (x, y), y from the top, through the interactor.
  ViewerPick ClickAt(int x, int y);
  const ViewerPick& last_pick() const;
  // The window's current image (BGR).
  cv::Mat Capture();
  // Interactive loop until the window is closed or q / Escape.
  void Run();

  struct Impl;  // opaque (VTK inside viewer.cc)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace tubescope
