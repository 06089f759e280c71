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
    dic_epipolar.cc
    dic_grid.cc
    dic_refine.cc
    raw_dic_points.cc
    frame_pipeline.cc
    frame_uncertainty.cc
    height_field_mesh.cc
    learned_stagger.cc
    live_processing.cc
    local_bulge.cc
    metrics.cc
    radial_map.cc
    record_processing.cc
    result_store.cc
    shard_store.cc
    rig_drift.cc
    sections.cc
    specimen_frame.cc
    stagger_correction.cc
    stagger_training.cc
    stereo_reconstruction.cc
    surface_mesh.cc
    uncertainty.cc
    voxel_index.cc
  PUBLIC_DEPS
    tubescope::calibration tubescope::core
  PRIVATE_DEPS
    opencv_calib3d opencv_imgproc opencv_imgcodecs Ceres::ceres tubescope_pcl
    nlohmann_json::nlohmann_json tubescope_stagger_net)
# The shipped stagger model (issue 21) is found in the source tree's models/.
target_compile_definitions(tubescope_analysis PRIVATE
  TUBESCOPE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")

# libtorch's one translation unit, in a library of its own so that torch's include paths and
# definitions reach no other file (docs/building.md).
add_library(tubescope_stagger_net STATIC stagger_net.cc)
target_include_directories(tubescope_stagger_net PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(tubescope_stagger_net PUBLIC Eigen3::Eigen
                      PRIVATE ${TORCH_LIBRARIES} tubescope::core fmt::fmt)
tubescope_warnings(tubescope_stagger_net)

add_subdirectory(registration)
