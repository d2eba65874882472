# tests of posecast::estimators
posecast_test(estimators knn LIBS posecast::estimators)
posecast_test(estimators knn_index LIBS posecast::estimators)
posecast_test(estimators kmeans LIBS posecast::estimators)
posecast_test(estimators svm LIBS posecast::estimators)
posecast_test(estimators metrics LIBS posecast::estimators)
posecast_test(estimators protocols LIBS posecast::estimators)
posecast_test(estimators model_file LIBS posecast::estimators)
# features (Sec. 2.2): PCL stays inside the library, the tests see only posecast types
posecast_test(estimators point_cloud LIBS posecast::estimators posecast::testing)
posecast_test(estimators preprocessing LIBS posecast::estimators)
posecast_test(estimators hierarchy LIBS posecast::estimators)
posecast_test(estimators vfh LIBS posecast::estimators)
posecast_test(estimators shape_feature LIBS posecast::estimators posecast::testing)
posecast_test(estimators vish LIBS posecast::estimators posecast::testing)
posecast_test(estimators agex LIBS posecast::estimators posecast::testing)
posecast_test(estimators feature LIBS posecast::estimators posecast::testing)
posecast_test(estimators pose_model LIBS posecast::estimators)
posecast_test(estimators organised LIBS posecast::estimators posecast::testing)
posecast_test(estimators image_window LIBS posecast::estimators posecast::testing)
# the window searches' exact kernels, private to the library: its src/ on the include path
posecast_test(estimators window_kernels LIBS posecast::estimators)
target_include_directories(estimators_window_kernels_test PRIVATE
  ${PROJECT_SOURCE_DIR}/estimators/src)
