# A host project outside posecast's tree: finds the installed package and links the loader.
cmake_minimum_required(VERSION 3.22)
project(posecast_external_host LANGUAGES C)
find_package(posecast 0.1 REQUIRED)
# for install_test.cmake, which compares it with the installed header's version
message(STATUS "posecast_PLUGIN_ABI_VERSION: ${posecast_PLUGIN_ABI_VERSION}")
add_executable(external_host main.c)
set_target_properties(external_host PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(external_host PRIVATE posecast::plugin_loader)
target_compile_definitions(external_host PRIVATE
  POSECAST_PLUGIN_FILE="${posecast_PLUGIN_FILE}")
