# ctest -P script: installs the build into a fresh prefix and moves the tree elsewhere (a
# relocated install, as a package manager or a container image does it), configures and builds
# the external host project against it with find_package(posecast), checks that the package
# reports the ABI version of the installed header, runs the host with the package's plug-in
# path, through POSECAST_PLUGIN_PATH and through the package's folder alone, and runs the
# installed CLI: its plug-in and its data must be the moved tree's, not the build's.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DGENERATOR=... -P install_test.cmake
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

set(prefix ${WORK_DIR}/moved/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/staged)
file(MAKE_DIRECTORY ${WORK_DIR}/moved)
file(RENAME ${WORK_DIR}/staged ${prefix})
# nothing tells the installed files where the data is: they find it beside themselves
unset(ENV{POSECAST_DATA_DIR})
unset(ENV{POSECAST_DATA_PATH})
unset(ENV{POSECAST_PLUGIN_PATH})
set(ENV{XDG_DATA_HOME} ${WORK_DIR}/no-user-data)
foreach(f include/posecast/plugin/posecast_plugin.h include/posecast/plugin/loader.h
    lib/posecast/libposecast_plugin.so lib/libposecast_plugin_loader.a bin/posecast
    lib/cmake/posecast/posecastConfig.cmake share/posecast/presets/sr4000.yaml)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()

# a sanitizer build installs instrumented libraries: the host must be built the same way, by
# the same compiler (whose sanitizer runtimes the plug-in was built against)
set(host_flags)
if(SANITIZE)
  set(host_flags "-DCMAKE_C_COMPILER=${C_COMPILER}" "-DCMAKE_C_FLAGS=-fsanitize=address,undefined"
    "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined")
endif()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release ${host_flags})

# posecastConfig.cmake's posecast_PLUGIN_ABI_VERSION is the installed header's major.minor
set(header_version "")
foreach(part MAJOR MINOR)
  file(STRINGS ${prefix}/include/posecast/plugin/posecast_plugin.h line
    REGEX "^#define POSECAST_PLUGIN_ABI_${part} ")
  if(NOT line MATCHES "^#define POSECAST_PLUGIN_ABI_${part} +([0-9]+)")
    message(FATAL_ERROR "the installed posecast_plugin.h defines no POSECAST_PLUGIN_ABI_${part}")
  endif()
  list(APPEND header_version ${CMAKE_MATCH_1})
endforeach()
list(JOIN header_version "." header_version)
if(NOT last_output MATCHES "posecast_PLUGIN_ABI_VERSION: ([^\n]*)\n")
  message(FATAL_ERROR "the host project did not report posecast_PLUGIN_ABI_VERSION: ${last_output}")
endif()
if(NOT CMAKE_MATCH_1 STREQUAL header_version)
  message(FATAL_ERROR "posecastConfig.cmake reports ABI '${CMAKE_MATCH_1}', the installed "
    "posecast_plugin.h is ABI ${header_version}")
endif()
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/external_host)
if(NOT last_output MATCHES "loaded ${prefix}/lib/posecast/libposecast_plugin.so")
  message(FATAL_ERROR "unexpected output: ${last_output}")
endif()
set(ENV{POSECAST_PLUGIN_PATH} ${prefix}/lib/posecast)
run(${WORK_DIR}/build/external_host search)
unset(ENV{POSECAST_PLUGIN_PATH})
# no path and no POSECAST_PLUGIN_PATH: the loader searches the package's folder
run(${WORK_DIR}/build/external_host search)
if(NOT last_output MATCHES "loaded ${prefix}/lib/posecast/libposecast_plugin.so")
  message(FATAL_ERROR "the host did not find the package's plug-in: ${last_output}")
endif()
# the installed CLI finds its plug-in in ../lib/posecast
run(${prefix}/bin/posecast plugin info)
if(NOT last_output MATCHES "file: +${prefix}/lib/posecast/libposecast_plugin.so")
  message(FATAL_ERROR "the installed CLI loaded another plug-in: ${last_output}")
endif()
message(STATUS "installed CLI: ${last_output}")
run(${prefix}/bin/posecast data)
if(NOT last_output MATCHES "shipped +${prefix}/share/posecast\n")
  message(FATAL_ERROR "the installed CLI uses other data than the tree's: ${last_output}")
endif()
# the installed CLI renders through the installed plug-in, which finds bodies and clips itself
run(${prefix}/bin/posecast generate --frames 1 --out ${WORK_DIR}/generated)
if(NOT last_output MATCHES "through loaded ${prefix}/lib/posecast/libposecast_plugin.so")
  message(FATAL_ERROR "the installed CLI rendered through another plug-in: ${last_output}")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
