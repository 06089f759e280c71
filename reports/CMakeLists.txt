# tubescope_reports: CSV export and metric tables now; charts, VTK renderings, the HTML report
# and the viewer land with issue 7 (VTK stays inside this folder's .cc files).
tubescope_library(reports
  SOURCES
    csv_export.cc
    radial_map.cc
  PUBLIC_DEPS
    tubescope::analysis tubescope::core opencv_core
  PRIVATE_DEPS
    opencv_imgproc opencv_imgcodecs)
