posecast_module(core DEPS Eigen3::Eigen Threads::Threads)
target_compile_definitions(posecast_core PRIVATE
  POSECAST_SOURCE_DATA_DIR="${POSECAST_SOURCE_DATA_DIR}"
  POSECAST_INSTALL_DATA_DIR="${POSECAST_INSTALL_DATA_DIR}"
  POSECAST_VERSION="${PROJECT_VERSION}")
