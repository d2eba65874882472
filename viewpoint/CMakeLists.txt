# best-viewpoint selection for moving depth sensors (Sec. 5.2): candidate viewpoints around a
# person, the viewpoint model and its mappings, the robot's motion model, and the loop
posecast_module(viewpoint DEPS posecast::estimators posecast::scenarios)
