tubescope_test(tubescope_stereo_tests
  SOURCES reconstruction_test.cc dic_refine_test.cc dic_epipolar_test.cc
  DEPS tubescope::stereo tubescope::fit tubescope::sim tubescope_sim_cache opencv_calib3d
       opencv_imgcodecs)
