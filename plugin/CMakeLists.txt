# where an installed plug-in lives; the loader searches it last
set(POSECAST_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_PREFIX}/${POSECAST_PLUGIN_INSTALL_SUBDIR})

# the host-side loader: plain C, static, usable by any C or C++ host
add_library(posecast_plugin_loader STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/loader.c)
add_library(posecast::plugin_loader ALIAS posecast_plugin_loader)
set_target_properties(posecast_plugin_loader PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
  EXPORT_NAME plugin_loader)
target_include_directories(posecast_plugin_loader PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(posecast_plugin_loader PRIVATE
  POSECAST_PLUGIN_INSTALL_DIR="${POSECAST_PLUGIN_INSTALL_DIR}")
target_link_libraries(posecast_plugin_loader PUBLIC ${CMAKE_DL_LIBS})

# the plug-in: a shared library whose only exported symbol is posecast_plugin_query
add_library(posecast_plugin SHARED
  ${CMAKE_CURRENT_SOURCE_DIR}/src/plugin.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/instance.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/viewpoint_entry.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/config.cpp)
target_include_directories(posecast_plugin PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(posecast_plugin PRIVATE posecast::scenarios posecast::estimators
  posecast::viewpoint)
target_compile_definitions(posecast_plugin PRIVATE POSECAST_VERSION="${PROJECT_VERSION}")
set(plugin_version_script ${CMAKE_CURRENT_SOURCE_DIR}/src/posecast_plugin.map)
set_target_properties(posecast_plugin PROPERTIES
  OUTPUT_NAME posecast_plugin
  C_VISIBILITY_PRESET hidden
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LINK_DEPENDS ${plugin_version_script}
  # beside the CLI (build/bin), which looks beside itself before the install directory
  LIBRARY_OUTPUT_DIRECTORY ${POSECAST_BIN_DIR})
target_link_options(posecast_plugin PRIVATE
  "LINKER:--version-script=${plugin_version_script}" "LINKER:--exclude-libs,ALL")
# every symbol resolved at link time, except in a clang sanitizer build: clang links the ASan and
# UBSan runtimes into executables only, so a sanitized plug-in takes them from its host
if(NOT (POSECAST_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang"))
  target_link_options(posecast_plugin PRIVATE "LINKER:--no-undefined")
endif()

# the example host in plain C
add_executable(posecast_c_host ${CMAKE_CURRENT_SOURCE_DIR}/examples/c_host.c)
set_target_properties(posecast_c_host PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF)
target_link_libraries(posecast_c_host PRIVATE posecast::plugin_loader m)

# the example host of ABI 1.4: a sensor that moves to the best viewpoint, against the fixed one
add_executable(posecast_viewpoint_host ${CMAKE_CURRENT_SOURCE_DIR}/examples/viewpoint_host.c)
set_target_properties(posecast_viewpoint_host PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF)
target_link_libraries(posecast_viewpoint_host PRIVATE posecast::plugin_loader m)

install(TARGETS posecast_plugin LIBRARY DESTINATION ${POSECAST_PLUGIN_INSTALL_SUBDIR})
install(TARGETS posecast_plugin_loader EXPORT posecastTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/include/posecast/plugin/posecast_plugin.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/posecast/plugin/loader.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/posecast/plugin)
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/examples/c_host.c
  ${CMAKE_CURRENT_SOURCE_DIR}/examples/viewpoint_host.c
  DESTINATION ${CMAKE_INSTALL_DATADIR}/posecast/examples)
