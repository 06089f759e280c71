# tubescope_reports: CSV export, charts, VTK renderings, the HTML report, the frame sequence,
# .vtp export and the interactive viewer (VTK stays inside this folder's .cc files).
tubescope_library(reports
  SOURCES
    bulge_history.cc
    cycle_table.cc
    cycles_section.cc
    chart.cc
    cloud_render.cc
    csv_export.cc
    deformation_render.cc
    field_export.cc
    field_frames.cc
    gauge_export.cc
    gauge_section.cc
    field_h5.cc
    frame_meshes.cc
    frames_export.cc
    frame_sequence.cc
    html_report.cc
    measurement_field_tables.cc
    measurement_report.cc
    measurement_tables.cc
    report_summary.cc
    mesh_export.cc
    mesh_values.cc
    radial_map_render.cc
    stagger_methods_section.cc
    strain_section.cc
    store_series.cc
    viewer.cc
    vtk_capture.cc
  PUBLIC_DEPS
    tubescope::monitoring tubescope::surface tubescope::fields tubescope::database
    tubescope::record tubescope::util opencv_core
  PRIVATE_DEPS
    HDF5::HDF5 tubescope::results tubescope::calibration opencv_imgproc opencv_imgcodecs
    VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore VTK::RenderingOpenGL2
    VTK::FiltersSources VTK::RenderingAnnotation VTK::RenderingFreeType
    VTK::InteractionStyle VTK::InteractionWidgets VTK::IOExport VTK::IOXML VTK::ChartsCore VTK::ViewsContext2D VTK::RenderingContextOpenGL2)
vtk_module_autoinit(TARGETS tubescope_reports
  MODULES VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::InteractionStyle
          VTK::RenderingContextOpenGL2)
