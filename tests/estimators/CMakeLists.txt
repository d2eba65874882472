# tests of posecast::estimators
posecast_test(estimators knn LIBS posecast::estimators)
posecast_test(estimators kmeans LIBS posecast::estimators)
posecast_test(estimators svm LIBS posecast::estimators)
posecast_test(estimators metrics LIBS posecast::estimators)
posecast_test(estimators protocols LIBS posecast::estimators)
posecast_test(estimators model_file LIBS posecast::estimators)
posecast_test(estimators score LIBS posecast::estimators)
# score_test writes ITOP-style HDF5 fixtures with HDF5's C API
find_package(HDF5 REQUIRED COMPONENTS C)
target_include_directories(estimators_score_test PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(estimators_score_test PRIVATE ${HDF5_C_LIBRARIES})
