# tests of the plug-in ABI, its loader and its hosts
set(plugin_file $<TARGET_FILE:posecast_plugin>)

# In sanitizer builds, the plain-C hosts that dlopen the plug-in run without LeakSanitizer:
# its exit-time stop-the-world intermittently dies ("Tracer caught signal 11") while Embree's
# worker threads wind down in such a process. AddressSanitizer and UBSan stay on, and leak
# checking stays on for every other test, including the in-process loads of the plug-in.
set(c_host_env "")
if(POSECAST_SANITIZE)
  set(c_host_env "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# fake plug-ins for the loader's version checks
foreach(fake major2 minor9 short no_symbol v10 v11_short v13 v14_short caps)
  add_library(fake_${fake} MODULE ${CMAKE_CURRENT_SOURCE_DIR}/fake_plugin.c)
  target_include_directories(fake_${fake} PRIVATE ${PROJECT_SOURCE_DIR}/plugin/include)
  set_target_properties(fake_${fake} PROPERTIES PREFIX "lib" OUTPUT_NAME fake_${fake}
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fakes)
endforeach()
target_compile_definitions(fake_major2 PRIVATE FAKE_ABI_VERSION=0x20000u
  FAKE_TABLE_SIZE=0)
target_compile_definitions(fake_minor9 PRIVATE FAKE_ABI_VERSION=0x10009u
  FAKE_TABLE_SIZE=0)
target_compile_definitions(fake_short PRIVATE FAKE_ABI_VERSION=0x10000u FAKE_TABLE_SIZE=48)
target_compile_definitions(fake_no_symbol PRIVATE FAKE_NO_SYMBOL)
target_compile_definitions(fake_v10 PRIVATE FAKE_ABI_VERSION=0x10000u FAKE_TABLE_1_0)
target_compile_definitions(fake_v11_short PRIVATE FAKE_ABI_VERSION=0x10001u FAKE_TABLE_1_0)
target_compile_definitions(fake_v13 PRIVATE FAKE_ABI_VERSION=0x10003u FAKE_TABLE_1_3)
target_compile_definitions(fake_v14_short PRIVATE FAKE_ABI_VERSION=0x10004u FAKE_TABLE_1_3)
# this ABI's full table claiming depth, estimate and two bits no ABI defines (plugin info)
target_compile_definitions(fake_caps PRIVATE FAKE_ABI_VERSION=POSECAST_PLUGIN_ABI_VERSION
  FAKE_TABLE_SIZE=0 "FAKE_CAPABILITIES=(POSECAST_CAP_DEPTH|POSECAST_CAP_ESTIMATE|0x300u)")

posecast_test(plugin abi LIBS posecast::plugin_loader posecast::scenarios)
target_compile_definitions(plugin_abi_test PRIVATE POSECAST_PLUGIN_FILE="${plugin_file}"
  FAKE_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/fakes")
add_dependencies(plugin_abi_test posecast_plugin fake_major2 fake_minor9 fake_short
  fake_no_symbol)

# ABI 1.5: the occlusion ground truth of posecast_frame, and 1.4-sized frames
posecast_test(plugin occlusion_abi LIBS posecast::plugin_loader posecast::scenarios)
target_compile_definitions(plugin_occlusion_abi_test PRIVATE POSECAST_PLUGIN_FILE="${plugin_file}")
add_dependencies(plugin_occlusion_abi_test posecast_plugin)

# ABI 1.1: load_model() and estimate() against EstimateWorldPose, and 1.0-sized tables
posecast_test(plugin estimate_abi LIBS posecast::plugin_loader posecast::experiments)
target_compile_definitions(plugin_estimate_abi_test PRIVATE POSECAST_PLUGIN_FILE="${plugin_file}"
  FAKE_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/fakes")
add_dependencies(plugin_estimate_abi_test posecast_plugin fake_v10 fake_v11_short)

# ABI 1.4: load_viewmodel() and suggest_viewpoint() against the viewpoint API's decision and the
# moving-sensor loop; 1.3-sized tables, bad arguments and files (viewpoint_abi_errors)
foreach(name viewpoint_abi viewpoint_abi_errors)
  posecast_test(plugin ${name} LIBS posecast::plugin_loader posecast::experiments
    posecast::viewpoint)
  target_compile_definitions(plugin_${name}_test PRIVATE POSECAST_PLUGIN_FILE="${plugin_file}"
    FAKE_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/fakes")
  add_dependencies(plugin_${name}_test posecast_plugin fake_v13 fake_v14_short)
endforeach()

# the example host of ABI 1.4 on a tiny viewpoint model
posecast_test(plugin viewpoint_host LIBS posecast::experiments posecast::viewpoint)
target_compile_definitions(plugin_viewpoint_host_test PRIVATE POSECAST_PLUGIN_FILE="${plugin_file}"
  VIEWPOINT_HOST="$<TARGET_FILE:posecast_viewpoint_host>" C_HOST_ENV="${c_host_env}")
add_dependencies(plugin_viewpoint_host_test posecast_plugin posecast_viewpoint_host)

posecast_test(plugin c_host LIBS posecast::experiments)
target_compile_definitions(plugin_c_host_test PRIVATE POSECAST_PLUGIN_FILE="${plugin_file}"
  C_HOST="$<TARGET_FILE:posecast_c_host>" C_HOST_ENV="${c_host_env}")
add_dependencies(plugin_c_host_test posecast_plugin posecast_c_host)

# plain C: dlopen the plug-in and call it without the loader
add_executable(plugin_c_dlopen_test ${CMAKE_CURRENT_SOURCE_DIR}/c_dlopen_test.c)
set_target_properties(plugin_c_dlopen_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_include_directories(plugin_c_dlopen_test PRIVATE ${PROJECT_SOURCE_DIR}/plugin/include)
target_link_libraries(plugin_c_dlopen_test PRIVATE ${CMAKE_DL_LIBS} m)
add_dependencies(plugin_c_dlopen_test posecast_plugin)
add_test(NAME plugin.c_dlopen COMMAND plugin_c_dlopen_test ${plugin_file})
set_tests_properties(plugin.c_dlopen PROPERTIES
  ENVIRONMENT "POSECAST_DATA_DIR=${POSECAST_SOURCE_DATA_DIR}")
if(c_host_env)
  set_property(TEST plugin.c_dlopen APPEND PROPERTY ENVIRONMENT "${c_host_env}")
endif()

# the header compiles as C99 on its own and as C++
add_library(plugin_header_c99 OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/header_c99.c)
set_target_properties(plugin_header_c99 PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF)
target_include_directories(plugin_header_c99 PRIVATE ${PROJECT_SOURCE_DIR}/plugin/include)
target_compile_options(plugin_header_c99 PRIVATE -pedantic-errors -Werror)

# only the query function is exported
add_test(NAME plugin.exports_only_query COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM}
  -DPLUGIN=${plugin_file} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)

# `posecast plugin info` prints the table
add_test(NAME plugin.cli_info COMMAND posecast plugin info ${plugin_file})
set_tests_properties(plugin.cli_info PROPERTIES
  PASS_REGULAR_EXPRESSION "abi: +1\\.5.*estimate viewpoint.*sensor\\.fov_x_deg +number")
add_test(NAME plugin.cli_info_refuses COMMAND posecast plugin info
  ${CMAKE_CURRENT_BINARY_DIR}/fakes/libfake_major2.so)
set_tests_properties(plugin.cli_info_refuses PROPERTIES WILL_FAIL ON)

# install into a temporary prefix and build a host project against it (needs the CLI and the
# plug-in built: `cmake --build . --target posecast posecast_plugin` before ctest)
add_test(NAME plugin.install_and_find_package COMMAND ${CMAKE_COMMAND}
  -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/external
  -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test -DGENERATOR=${CMAKE_GENERATOR}
  -DSANITIZE=${POSECAST_SANITIZE} -DC_COMPILER=${CMAKE_C_COMPILER}
  -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(plugin.install_and_find_package PROPERTIES TIMEOUT 300)

