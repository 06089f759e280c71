# tubescope_analysis: the tube pipeline (stereo, filters, stagger, cylinder, specimen frame,
# meshing, sections, metrics, record processing, the result store, cloud I/O).
tubescope_library(analysis
  SOURCES
    bspline_image.cc
    bulge_watch.cc
    circle_fit.cc
    cloud_file_check.cc
    cloud_filters.cc
    cloud_io.cc
    cylinder_fit.cc
    cylinder_search.cc
    dic_refine.cc
    frame_pipeline.cc
    frame_uncertainty.cc
    height_field_mesh.cc
    live_processing.cc
    local_bulge.cc
    metrics.cc
    radial_map.cc
    record_processing.cc
    result_store.cc
    rig_drift.cc
    sections.cc
    specimen_frame.cc
    stagger_correction.cc
    stereo_reconstruction.cc
    surface_mesh.cc
    uncertainty.cc
    voxel_index.cc
  PUBLIC_DEPS
    tubescope::calibration tubescope::core
  PRIVATE_DEPS
    opencv_calib3d opencv_imgproc opencv_imgcodecs Ceres::ceres tubescope_pcl
    nlohmann_json::nlohmann_json)

add_subdirectory(registration)
