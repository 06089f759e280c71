# tubescope_tracking: material points followed through a test in each camera's images (IC-GN
# against the reference frame's subsets).
tubescope_library(tracking
  SOURCES
    camera_tracks.cc
    internal/frame_starts.cc
    stereo_tracks.cc
    surface_strain.cc
    subset_tracker.cc
  PUBLIC_DEPS
    tubescope::stereo tubescope::calibration tubescope::util opencv_core
  PRIVATE_DEPS
    Eigen3::Eigen opencv_imgproc opencv_calib3d)
# The matcher's sums vectorize as reductions (#pragma omp simd; no OpenMP runtime).
target_compile_options(tubescope_tracking PRIVATE -fopenmp-simd)
