# Benchmarks (Google Benchmark); not part of ctest. Build Release and run directly.
add_executable(tubescope_sim_bench sim_bench.cc)
target_link_libraries(tubescope_sim_bench PRIVATE tubescope::acquisition opencv_imgcodecs
                                                  benchmark::benchmark)
tubescope_warnings(tubescope_sim_bench)
