# tests of posecast::scenarios
find_package(GTest REQUIRED)
include(GoogleTest)

posecast_test(scenarios scenario LIBS posecast::scenarios)
posecast_test(scenarios trajectory LIBS posecast::scenarios)
posecast_test(scenarios simulation LIBS posecast::scenarios)
posecast_test(scenarios occluders LIBS posecast::scenarios)
# the shipped props are checked against what posecast_make_props writes
target_compile_definitions(scenarios_occluders_test PRIVATE
  POSECAST_MAKE_PROPS="$<TARGET_FILE:posecast_make_props>")
add_dependencies(scenarios_occluders_test posecast_make_props)
posecast_test(scenarios occlusion LIBS posecast::scenarios)
posecast_test(scenarios frame_memory LIBS posecast::scenarios)
