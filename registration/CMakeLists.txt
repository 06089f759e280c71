# tubescope_registration: the seeds' registration toolkit (PCF design clouds, ICP flavours,
# features + RANSAC, LUM/ELCH, multi-view models, region and solid-model evaluation). The
# tube pipeline does not link it.
tubescope_library(registration
  SOURCES
    features.cc
    icp.cc
    multiview.cc
    pcf.cc
    view_registration.cc
    solid_model.cc
  PUBLIC_DEPS
    tubescope::calibration tubescope::record tubescope::util opencv_core
  PRIVATE_DEPS
    opencv_features2d opencv_flann opencv_imgproc tubescope_pcl)
# GCC 12 reports -Warray-bounds false positives inside Eigen's SSE code as instantiated by
# PCL's registration templates (Umeyama, SVD estimation), and -Wuse-after-free in Eigen's
# temporaries under the colour ICP's templates; our code is not involved.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(features.cc icp.cc multiview.cc
                              PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds;-Wno-use-after-free")
endif()
