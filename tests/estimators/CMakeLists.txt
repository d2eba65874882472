# tests of posecast::estimators
posecast_test(estimators knn LIBS posecast::estimators)
posecast_test(estimators kmeans LIBS posecast::estimators)
posecast_test(estimators svm LIBS posecast::estimators)
posecast_test(estimators metrics LIBS posecast::estimators)
posecast_test(estimators protocols LIBS posecast::estimators)
posecast_test(estimators model_file LIBS posecast::estimators)
