# tubescope_stagger: the stagger correction between pairs: the geometric slice fit and the
# learned (PointNet++) estimate, whose network lives in a libtorch module of its own.
tubescope_library(stagger
  SOURCES
    learned_stagger.cc
    stagger_correction.cc
    stagger_net.cc
  PUBLIC_DEPS
    tubescope::util Eigen3::Eigen
  PRIVATE_DEPS
    tubescope::fit Ceres::ceres ${CMAKE_DL_LIBS})
# The shipped stagger model is found in the source tree's models/, the libtorch module beside
# the build's other outputs.
target_compile_definitions(tubescope_stagger PRIVATE
  TUBESCOPE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  TUBESCOPE_STAGGER_MODULE="$<TARGET_FILE:tubescope_stagger_torch>")
add_dependencies(tubescope_stagger tubescope_stagger_torch)

# libtorch's one translation unit, a module of its own opened (dlopen) when a network is first
# made or read (internal/stagger_backend.h): torch's include paths and definitions reach no
# other file, and only the processes that use the learned stagger load libtorch
# (docs/building.md). It links libtorch and fmt alone.
add_library(tubescope_stagger_torch MODULE stagger_torch.cc)
target_include_directories(tubescope_stagger_torch PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_stagger_torch PRIVATE Eigen3::Eigen ${TORCH_LIBRARIES} fmt::fmt)
tubescope_warnings(tubescope_stagger_torch)
