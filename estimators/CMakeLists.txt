posecast_module(estimators DEPS posecast::core)

# libsvm (Debian's libsvm-dev ships no CMake config), privately: no libsvm type in a header
find_path(LIBSVM_INCLUDE_DIR libsvm/svm.h REQUIRED)
find_library(LIBSVM_LIBRARY NAMES svm REQUIRED)
target_include_directories(posecast_estimators PRIVATE ${LIBSVM_INCLUDE_DIR})
target_link_libraries(posecast_estimators PRIVATE ${LIBSVM_LIBRARY})

# PCL for normals, VFH, k-d trees and the statistical outlier filter, privately: PCL headers
# appear only in src/preprocessing.cpp and src/vfh.cpp. Never add -march=native / -mavx2 to
# this target: Debian's PCL is built for 16-byte alignment and mixed alignments crash in free().
find_package(PCL 1.13 REQUIRED COMPONENTS common features search kdtree io filters)
target_include_directories(posecast_estimators SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(posecast_estimators PRIVATE ${PCL_DEFINITIONS})
# only the components used, not io's VTK / OpenNI closure
target_link_libraries(posecast_estimators PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_FEATURES_LIBRARIES}
  ${PCL_SEARCH_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_FILTERS_LIBRARIES})

# faiss (Debian's libfaiss-dev, a static library on BLAS/LAPACK and OpenMP) for the k-NN search
# indexes, privately: faiss headers appear only in src/knn_index.cpp
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(faiss REQUIRED)
target_link_libraries(posecast_estimators PRIVATE faiss OpenMP::OpenMP_CXX)
