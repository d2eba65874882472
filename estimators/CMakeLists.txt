posecast_module(estimators DEPS posecast::core)

# libsvm (Debian's libsvm-dev ships no CMake config), privately: no libsvm type in a header
find_path(LIBSVM_INCLUDE_DIR libsvm/svm.h REQUIRED)
find_library(LIBSVM_LIBRARY NAMES svm REQUIRED)
target_include_directories(posecast_estimators PRIVATE ${LIBSVM_INCLUDE_DIR})
target_link_libraries(posecast_estimators PRIVATE ${LIBSVM_LIBRARY})

# HDF5's C API for reading ITOP-style prediction files (score.h), privately
find_package(HDF5 REQUIRED COMPONENTS C)
target_include_directories(posecast_estimators PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(posecast_estimators PRIVATE ${HDF5_C_DEFINITIONS} ${HDF5_DEFINITIONS})
target_link_libraries(posecast_estimators PRIVATE ${HDF5_C_LIBRARIES})
