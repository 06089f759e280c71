# tubescope_reports: CSV export and metric tables now; charts, VTK renderings, the HTML report
# and the viewer land with issue 7 (VTK stays inside this folder's .cc files).
tubescope_library(reports
  SOURCES
    chart.cc
    csv_export.cc
    deformation_render.cc
    diameter_chart.cc
    html_report.cc
    radial_map.cc
    vtk_capture.cc
  PUBLIC_DEPS
    tubescope::analysis tubescope::core opencv_core
  PRIVATE_DEPS
    opencv_imgproc opencv_imgcodecs
    VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore VTK::RenderingOpenGL2
    VTK::FiltersSources VTK::RenderingAnnotation VTK::RenderingFreeType
    VTK::InteractionStyle VTK::ChartsCore VTK::ViewsContext2D VTK::RenderingContextOpenGL2)
vtk_module_autoinit(TARGETS tubescope_reports
  MODULES VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::InteractionStyle
          VTK::RenderingContextOpenGL2)
