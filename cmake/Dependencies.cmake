# Every find_package of the project lives here, against Debian 12's packages.
# Only imported targets are used downstream.

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d)
find_package(SQLite3 3.40 REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(HDF5 1.10 REQUIRED COMPONENTS C)  # field exports (export --fields-h5)

# PCL pulls in VTK; both are only linked PRIVATE into analysis/ and reports/.
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search filters features
             surface registration sample_consensus segmentation)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel RenderingCore
             RenderingOpenGL2 InteractionStyle InteractionWidgets IOExport IOImage IOPLY IOXML ChartsCore ViewsContext2D
             RenderingContextOpenGL2 RenderingFreeType RenderingAnnotation FiltersSources
             GUISupportQt)  # GUISupportQt: QVTKOpenGLNativeWidget for the console
# The operator console (app/console/): Qt 5 widgets and VTK's Qt widget.
find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets Test)
# The learned stagger correction: libtorch, CPU, linked into analysis/stagger/stagger_net.cc
# only. TorchConfig also appends its flags to CMAKE_CXX_FLAGS (the C++11 ABI, the default).
find_package(Torch REQUIRED)

find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8>=0.8.20)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)  # strict YAML check before FileStorage

if(TUBESCOPE_BUILD_TESTS)
  find_package(GTest 1.12 REQUIRED)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)  # tests/architecture/function_lengths.py
endif()
if(TUBESCOPE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# PCL exports plain variables, not one target per component on every version: wrap them.
if(NOT TARGET tubescope_pcl)
  add_library(tubescope_pcl INTERFACE)
  target_include_directories(tubescope_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
  target_link_libraries(tubescope_pcl INTERFACE ${PCL_LIBRARIES})
  target_compile_definitions(tubescope_pcl INTERFACE ${PCL_DEFINITIONS})
endif()
