# Benchmarks (Google Benchmark); not part of ctest. Build Release and run directly.
add_executable(tubescope_sim_bench sim_bench.cc)
target_link_libraries(tubescope_sim_bench PRIVATE tubescope::sim opencv_imgcodecs
                                                  benchmark::benchmark)
tubescope_warnings(tubescope_sim_bench)

add_executable(tubescope_calibration_bench calibration_bench.cc)
target_link_libraries(tubescope_calibration_bench PRIVATE tubescope::calibration
                                                          tubescope::sim benchmark::benchmark)
tubescope_warnings(tubescope_calibration_bench)

# The benches' simulated records (rendered once, calibrated, processed fresh).
add_library(tubescope_bench_record STATIC bench_record.cc)
target_include_directories(tubescope_bench_record PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_bench_record PUBLIC tubescope::calibration tubescope::sim)
tubescope_warnings(tubescope_bench_record)

# The sigmas' validation: coverage of the sigmas on >= 20 records (tests/bench/uncertainty_bench.cc).
add_executable(tubescope_uncertainty_bench uncertainty_bench.cc)
target_link_libraries(tubescope_uncertainty_bench PRIVATE tubescope_bench_record
                                                          tubescope::processing CLI11::CLI11)
tubescope_warnings(tubescope_uncertainty_bench)
# Accuracy and uncertainty on the validation family's drawn rigs (tests/bench/rig_family_bench.cc).
add_executable(tubescope_rig_family_bench rig_family_bench.cc)
target_link_libraries(tubescope_rig_family_bench PRIVATE tubescope_bench_record
                                                         tubescope::processing CLI11::CLI11)
tubescope_warnings(tubescope_rig_family_bench)
# Does the draws' chain respond to a calibration error as the pipeline does (one record's frame)?
add_executable(tubescope_uncertainty_probe uncertainty_probe.cc)
target_link_libraries(tubescope_uncertainty_probe PRIVATE tubescope_bench_record
                                                          tubescope::processing CLI11::CLI11)
tubescope_warnings(tubescope_uncertainty_probe)

# Accuracy + speed table of `tubescope process` (tests/bench/process_bench.cc). Also run by
# `ctest -L accuracy` with --check (minutes: renders and calibrates full records).
add_executable(tubescope_process_bench process_bench.cc)
target_include_directories(tubescope_process_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_process_bench PRIVATE tubescope_bench_record
                                                      tubescope::reports tubescope::processing
                                                      tubescope::calibration
                                                      tubescope::sim CLI11::CLI11
                                                      opencv_calib3d opencv_imgcodecs)
tubescope_warnings(tubescope_process_bench)
add_test(NAME accuracy.default_preset
         COMMAND tubescope_process_bench --preset default --check
                 --dir ${CMAKE_BINARY_DIR}/accuracy/default)
add_test(NAME accuracy.disturbed_preset
         COMMAND tubescope_process_bench --preset disturbed --check
                 --dir ${CMAKE_BINARY_DIR}/accuracy/disturbed)
set_tests_properties(accuracy.default_preset accuracy.disturbed_preset PROPERTIES
                     LABELS accuracy TIMEOUT 1800)
# The quick accuracy guard of the default run: the short demo record (4 frames, pair B moved
# from frame 2), processed with the simulator's exact calibration and with our own, against the
# accuracy bars (MAE <= 0.3 mm, max <= 1.0 mm, >= 5x below uncorrected, shift within 0.3 mm).
# They share the rendered record, so they run one after the other.
foreach(calibration true calibrated)
  add_test(NAME accuracy_quick.demo_${calibration}_calibration
           COMMAND tubescope_process_bench --preset demo --check --calibration ${calibration}
                   --jobs 2 --dir ${CMAKE_BINARY_DIR}/accuracy-quick/demo)
  set_tests_properties(accuracy_quick.demo_${calibration}_calibration PROPERTIES
                       LABELS accuracy_quick TIMEOUT 900 RESOURCE_LOCK accuracy_quick_record)
endforeach()

# Speed of `tubescope report` on a synthetic 100-frame record (needs X: xvfb-run).
add_executable(tubescope_report_bench report_bench.cc)
target_include_directories(tubescope_report_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_report_bench PRIVATE tubescope::reports tubescope_synthetic_record
                                                     CLI11::CLI11)
tubescope_warnings(tubescope_report_bench)

# Live acquisition soak (4 fake GigE cameras, 1 shot/s, 10 min; needs root): ctest -L soak.
add_executable(tubescope_acquisition_soak acquisition_soak.cc)
target_include_directories(tubescope_acquisition_soak PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_acquisition_soak PRIVATE tubescope_live_test_support CLI11::CLI11)
tubescope_warnings(tubescope_acquisition_soak)
add_test(NAME soak.live_acquisition_10min COMMAND tubescope_acquisition_soak --minutes 10 --check
                                                 --dir ${CMAKE_BINARY_DIR}/soak/acquisition)
set_tests_properties(soak.live_acquisition_10min PROPERTIES LABELS soak TIMEOUT 900
                     RESOURCE_LOCK gige_loopback)

# Registration tables (ICP flavours, success by initial angle, LUM vs ELCH): prints markdown.
add_executable(tubescope_registration_bench registration_bench.cc)
target_link_libraries(tubescope_registration_bench PRIVATE tubescope_registration_scenes
                                                           CLI11::CLI11)
tubescope_warnings(tubescope_registration_bench)

# Local against Slurm processing of one record, timed in the same run (a single-node
# Slurm started by the bench; needs root, slurm-wlm and munge).
add_executable(tubescope_cluster_bench cluster_bench.cc)
target_include_directories(tubescope_cluster_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_cluster_bench PRIVATE tubescope_bench_record tubescope_local_slurm
                                                      CLI11::CLI11)
tubescope_warnings(tubescope_cluster_bench)
add_dependencies(tubescope_cluster_bench tubescope)

# The DIC matcher's disparity error by angle around the tube against the affine
# subset's curvature bias (one frame of a bench record, exact calibration).
add_executable(tubescope_dic_bias_probe dic_bias_probe.cc)
target_include_directories(tubescope_dic_bias_probe PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_dic_bias_probe PRIVATE tubescope::pipeline tubescope::calibration
                                                       tubescope::sim CLI11::CLI11)
tubescope_warnings(tubescope_dic_bias_probe)

# The learned stagger's shift error on processed records, per way of applying it.
add_executable(tubescope_stagger_bench stagger_bench.cc)
target_include_directories(tubescope_stagger_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_stagger_bench PRIVATE tubescope::processing CLI11::CLI11)
tubescope_warnings(tubescope_stagger_bench)

# Material points and strain of one pair against the simulator's truth (tests/bench/tracking_bench.cc).
add_executable(tubescope_tracking_bench tracking_bench.cc)
target_include_directories(tubescope_tracking_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_tracking_bench PRIVATE tubescope_bench_record tubescope::tracking
                                                       tubescope::sim opencv_imgcodecs CLI11::CLI11
                                                       fmt::fmt)
tubescope_warnings(tubescope_tracking_bench)

# The fields of `tubescope process` against the simulator's truth (tests/bench/field_bench.cc).
add_executable(tubescope_field_bench field_bench.cc shape_from_tracks.cc)
target_include_directories(tubescope_field_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_field_bench PRIVATE tubescope_bench_record tubescope::processing
                                                    tubescope::fields tubescope::sim CLI11::CLI11
                                                    fmt::fmt)
tubescope_warnings(tubescope_field_bench)

# The IC-GN matcher's points per second per core against its arithmetic floor
# (tests/bench/matcher_bench.cc).
add_executable(tubescope_matcher_bench matcher_bench.cc)
target_include_directories(tubescope_matcher_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_matcher_bench PRIVATE tubescope_bench_record tubescope::tracking
                                                      tubescope::sim tubescope::util
                                                      opencv_imgcodecs CLI11::CLI11 fmt::fmt)
tubescope_warnings(tubescope_matcher_bench)
