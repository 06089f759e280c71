# tubescope_stereo: one pair's images to world points: rectification, SGBM, the DIC matchers
# (rectified and raw-image), the cubic B-spline image.
tubescope_library(stereo
  SOURCES
    bspline_image.cc
    dic_epipolar.cc
    dic_refine.cc
    internal/dic_grid.cc
    internal/raw_dic_points.cc
    stereo_reconstruction.cc
  PUBLIC_DEPS
    tubescope::calibration tubescope::record opencv_core
  PRIVATE_DEPS
    tubescope::util opencv_calib3d opencv_imgproc)
# The matcher's sums vectorize as reductions (#pragma omp simd; no OpenMP runtime).
target_compile_options(tubescope_stereo PRIVATE -fopenmp-simd)
