# the `posecast` command line: a host of the plug-in like any other, one file per command group
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(posecast ${cli_sources})
target_link_libraries(posecast PRIVATE posecast::experiments posecast::datasets posecast::viewpoint
  posecast::plugin_loader CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(posecast PRIVATE
  POSECAST_PLUGIN_INSTALL_SUBDIR="${POSECAST_PLUGIN_INSTALL_SUBDIR}")
# the plug-in sits beside the executable in the build tree
set_target_properties(posecast PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${POSECAST_BIN_DIR})
add_dependencies(posecast posecast_plugin)
install(TARGETS posecast RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
