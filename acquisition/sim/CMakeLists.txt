tubescope_library(sim
  SOURCES
    render.cc
    like_record.cc
    material_truth.cc
    rig_family.cc
    true_calibration.cc
    scene.cc
    sim_camera.cc
    sim_config.cc
    sim_rig.cc
    simulate_record.cc
    texture.cc
  PUBLIC_DEPS
    tubescope::calibration tubescope::record tubescope::util opencv_core
  PRIVATE_DEPS
    opencv_imgproc opencv_imgcodecs opencv_calib3d Threads::Threads
    nlohmann_json::nlohmann_json)
