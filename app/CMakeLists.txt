add_subdirectory(console)

add_executable(tubescope
  acquire_command.cc
  calibrate_command.cc
  cluster_commands.cc
  cluster_plan.cc
  console_command.cc
  demo_command.cc
  export_command.cc
  fake_cameras_command.cc
  gauge_log_command.cc
  main.cc
  measurement_report_command.cc
  info_command.cc
  live_summary.cc
  load_history_command.cc
  process_command.cc
  noise_floor_command.cc
  number_list.cc
  register_command.cc
  register_views_command.cc
  report_command.cc
  progress_bar.cc
  simulate_command.cc
  stop_signal.cc
  summary_format.cc
  train_stagger_command.cc
  train_stagger_like.cc)
target_include_directories(tubescope PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope PRIVATE tubescope::console tubescope::reports tubescope::registration
                                        tubescope::processing tubescope::results tubescope::fields
                                        tubescope::monitoring tubescope::surface tubescope::cloud
                                        tubescope::acquisition
                                        tubescope::sim tubescope::calibration tubescope::database
                                        tubescope::record tubescope::util
                                        CLI11::CLI11)
tubescope_warnings(tubescope)
