find_package(GTest REQUIRED)
include(GoogleTest)
add_subdirectory(core)
add_subdirectory(bodies)
add_subdirectory(renderer)
add_subdirectory(estimators)
add_subdirectory(scenarios)
add_subdirectory(datasets)
add_subdirectory(viewpoint)
add_subdirectory(experiments)
add_subdirectory(plugin)
add_subdirectory(cli)
if(POSECAST_FUZZ)
  # libFuzzer targets, one per reader; CTest replays each one's corpus
  add_subdirectory(fuzz)
endif()

# module boundaries: includes follow each CMakeLists.txt's links, no cycle, the README's layout
# table agrees, no source file over 600 lines
add_test(NAME layout.module_boundaries
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layout.py ${PROJECT_SOURCE_DIR})
