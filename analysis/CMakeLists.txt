tubescope_library(analysis
  SOURCES
    circle_fit.cc
    cloud_filters.cc
    cloud_io.cc
    cylinder_fit.cc
    cylinder_search.cc
    frame_pipeline.cc
    metrics.cc
    record_processing.cc
    registration/features.cc
    registration/icp.cc
    registration/multiview.cc
    registration/pcf.cc
    registration/view_registration.cc
    registration/solid_model.cc
    sections.cc
    specimen_frame.cc
    stagger_correction.cc
    stereo_reconstruction.cc
    surface_mesh.cc
  PUBLIC_DEPS
    tubescope::calibration tubescope::core
  PRIVATE_DEPS
    opencv_calib3d opencv_features2d opencv_flann opencv_imgproc opencv_imgcodecs Ceres::ceres tubescope_pcl
    nlohmann_json::nlohmann_json)
# GCC 12 reports -Warray-bounds false positives inside Eigen's SSE code as instantiated by
# PCL's registration templates (Umeyama, SVD estimation), and -Wuse-after-free in Eigen's
# temporaries under the colour ICP's templates; our code is not involved.
set_source_files_properties(registration/features.cc registration/icp.cc registration/multiview.cc
                            PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds;-Wno-use-after-free")
