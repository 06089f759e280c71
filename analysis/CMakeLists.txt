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
    stagger_net.cc
    stagger_training.cc
    stereo_reconstruction.cc
    surface_mesh.cc
    uncertainty.cc
    voxel_index.cc
  PUBLIC_DEPS
    tubescope::calibration tubescope::core
  PRIVATE_DEPS
    opencv_calib3d opencv_imgproc opencv_imgcodecs Ceres::ceres tubescope_pcl
    nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# The shipped stagger model (issue 21) is found in the source tree's models/, the libtorch
# module beside the build's other outputs.
target_compile_definitions(tubescope_analysis PRIVATE
  TUBESCOPE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  TUBESCOPE_STAGGER_MODULE="$<TARGET_FILE:tubescope_stagger_torch>")
add_dependencies(tubescope_analysis tubescope_stagger_torch)

# libtorch's one translation unit, a module of its own opened (dlopen) when a network is first
# made or read (analysis/stagger_backend.h): torch's include paths and definitions reach no
# other file, and only the processes that use the learned stagger load libtorch
# (docs/building.md). It links libtorch and fmt alone.
add_library(tubescope_stagger_torch MODULE stagger_torch.cc)
target_include_directories(tubescope_stagger_torch PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_stagger_torch PRIVATE Eigen3::Eigen ${TORCH_LIBRARIES} fmt::fmt)
tubescope_warnings(tubescope_stagger_torch)

add_subdirectory(registration)
