# tubescope_processing: records through the frame pipeline: `process` (resumable, parallel
# frames), the live processing stage, training the learned stagger, the Slurm client.
tubescope_library(processing
  SOURCES
    field_processing.cc
    live_processing.cc
    record_processing.cc
    slurm.cc
    stagger_rig.cc
    stagger_training.cc
  PUBLIC_DEPS
    tubescope::fields tubescope::pipeline tubescope::monitoring tubescope::results tubescope::stagger
    tubescope::database tubescope::record tubescope::util
  PRIVATE_DEPS
    tubescope::cloud tubescope::surface tubescope::calibration opencv_imgcodecs
    nlohmann_json::nlohmann_json)
