# tubescope_sim (acquisition/sim/): the simulated rig. It renders records, it is not a camera,
# so it depends on core and calibration only and carries no Aravis.
add_subdirectory(sim)

# tubescope_acquisition: live GigE Vision capture through Aravis (acquisition/live/).
tubescope_library(acquisition
  SOURCES
    live/aravis_camera.cc
    live/calibration_capture.cc
    live/fake_camera.cc
    live/host_interfaces.cc
    live/loopback_addresses.cc
    live/shot_recorder.cc
    live/shot_store.cc
    live/streamed_frames.cc
    live/test_shot.cc
  PUBLIC_DEPS
    tubescope::calibration tubescope::database tubescope::record tubescope::util opencv_core
  PRIVATE_DEPS
    opencv_imgproc opencv_imgcodecs PkgConfig::ARAVIS Threads::Threads nlohmann_json::nlohmann_json)
