# tubescope_console (app/console/): the operator console, Qt 5 widgets and VTK's Qt
# widget on top of reports and the live engine. Qt and VTK headers stay in this folder.
add_library(tubescope_console STATIC
  chart_widget.cc
  console_app.cc
  console_window.cc
  display_thread.cc
  engine.cc
  go_no_go.cc
  scene_view.cc
  snapshot.cc)
add_library(tubescope::console ALIAS tubescope_console)
set_target_properties(tubescope_console PROPERTIES AUTOMOC ON)
target_include_directories(tubescope_console PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_console
  PUBLIC tubescope::reports tubescope::processing tubescope::acquisition tubescope::surface
         tubescope::database tubescope::record Qt5::Widgets opencv_core
  PRIVATE tubescope::monitoring tubescope::results tubescope::calibration
          tubescope::util opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json fmt::fmt
          VTK::GUISupportQt VTK::RenderingOpenGL2 VTK::RenderingCore VTK::CommonCore
          VTK::FiltersSources VTK::RenderingAnnotation VTK::RenderingFreeType
          VTK::InteractionStyle)
vtk_module_autoinit(TARGETS tubescope_console
  MODULES VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::InteractionStyle)
tubescope_warnings(tubescope_console)
