# experiments over datasets and simulations: feature extraction and its cache, the protocol
# runner, result tables, results.json, plots, scoring, and one file per experiment
find_package(nlohmann_json 3 REQUIRED)
posecast_module(experiments DEPS posecast::datasets posecast::estimators posecast::scenarios
  posecast::viewpoint
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
