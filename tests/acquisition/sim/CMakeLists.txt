# The simulated rig: camera model, scene, rendered calibration views, whole records.
tubescope_test(tubescope_sim_tests
  SOURCES sim_camera_test.cc scene_test.cc sim_calibration_test.cc simulate_record_test.cc
          rig_family_test.cc like_record_test.cc
          material_truth_test.cc
  DEPS tubescope::sim opencv_calib3d opencv_imgcodecs)
