tubescope_library(acquisition
  SOURCES
    live/aravis_camera.cc
    live/calibration_capture.cc
    live/fake_camera.cc
    live/shot_recorder.cc
    sim/render.cc
    sim/true_calibration.cc
    sim/scene.cc
    sim/sim_camera.cc
    sim/sim_config.cc
    sim/sim_rig.cc
    sim/simulate_record.cc
    sim/texture.cc
  PUBLIC_DEPS
    tubescope::calibration tubescope::core opencv_core
  PRIVATE_DEPS
    opencv_imgproc opencv_imgcodecs opencv_calib3d PkgConfig::ARAVIS Threads::Threads)
