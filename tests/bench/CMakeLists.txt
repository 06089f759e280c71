# Benchmarks (Google Benchmark); not part of ctest. Build Release and run directly.
add_executable(tubescope_sim_bench sim_bench.cc)
target_link_libraries(tubescope_sim_bench PRIVATE tubescope::acquisition opencv_imgcodecs
                                                  benchmark::benchmark)
tubescope_warnings(tubescope_sim_bench)

add_executable(tubescope_calibration_bench calibration_bench.cc)
target_link_libraries(tubescope_calibration_bench PRIVATE tubescope::calibration
                                                          tubescope::acquisition benchmark::benchmark)
tubescope_warnings(tubescope_calibration_bench)
