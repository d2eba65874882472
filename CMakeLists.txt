cmake_minimum_required(VERSION 3.22)
project(posecast VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(POSECAST_BUILD_TESTS "Build the test suite" ON)
option(POSECAST_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(POSECAST_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(POSECAST_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # Eigen stops trusting glibc's 16-byte malloc alignment under ASan and then frees with its own
  # offset-header scheme; Debian's PCL, built without ASan, allocates Eigen members with plain
  # malloc, so freeing them here read the bytes before the block. Keep the same scheme as PCL.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
option(POSECAST_FUZZ "Build the libFuzzer targets of tests/fuzz (clang, with POSECAST_SANITIZE)" OFF)
if(POSECAST_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "POSECAST_FUZZ needs clang (libFuzzer), but the compilers are "
      "${CMAKE_C_COMPILER_ID} / ${CMAKE_CXX_COMPILER_ID}: configure a fresh build tree with "
      "-DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  if(NOT POSECAST_SANITIZE)
    message(FATAL_ERROR "POSECAST_FUZZ needs POSECAST_SANITIZE=ON: the fuzzers look for what "
      "ASan and UBSan report")
  endif()
  # coverage feedback from every library the fuzzers reach; only tests/fuzz links libFuzzer
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(PosecastModule)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)

# the shipped data: the source tree's data/ while building, the install tree's once installed
set(POSECAST_SOURCE_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(POSECAST_INSTALL_DATA_DIR ${CMAKE_INSTALL_FULL_DATADIR}/posecast)
set(POSECAST_DATA_INSTALL_SUBDIR ${CMAKE_INSTALL_DATADIR}/posecast)

# the CLI and the plug-in it loads, side by side in the build tree; the installed plug-in's
# folder (the loader searches it last)
set(POSECAST_BIN_DIR ${CMAKE_BINARY_DIR}/bin)
set(POSECAST_PLUGIN_INSTALL_SUBDIR ${CMAKE_INSTALL_LIBDIR}/posecast)

# modules, each depending only on those above it (README, "Layout")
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
# the headers of known-answer scenes the tests and benchmarks share (not installed)
add_subdirectory(testing)

if(POSECAST_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(POSECAST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/posecast)

# the CMake package: find_package(posecast) in a host project (cmake/posecastConfig.cmake.in)
include(CMakePackageConfigHelpers)
set(POSECAST_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/posecast)
# the plug-in ABI version has one source, the header's POSECAST_PLUGIN_ABI_MAJOR / _MINOR
set(abi_header ${PROJECT_SOURCE_DIR}/plugin/include/posecast/plugin/posecast_plugin.h)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${abi_header})
foreach(part MAJOR MINOR)
  file(STRINGS ${abi_header} abi_define REGEX "^#define POSECAST_PLUGIN_ABI_${part} +[0-9]+ *$")
  if(NOT abi_define MATCHES "^#define POSECAST_PLUGIN_ABI_${part} +([0-9]+) *$")
    message(FATAL_ERROR "${abi_header}: no '#define POSECAST_PLUGIN_ABI_${part} <number>'")
  endif()
  set(POSECAST_PLUGIN_ABI_${part} ${CMAKE_MATCH_1})
endforeach()
configure_package_config_file(cmake/posecastConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/posecastConfig.cmake
  INSTALL_DESTINATION ${POSECAST_CMAKE_INSTALL_DIR}
  PATH_VARS POSECAST_PLUGIN_INSTALL_SUBDIR POSECAST_DATA_INSTALL_SUBDIR CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/posecastConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(EXPORT posecastTargets NAMESPACE posecast:: DESTINATION ${POSECAST_CMAKE_INSTALL_DIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/posecastConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/posecastConfigVersion.cmake
  DESTINATION ${POSECAST_CMAKE_INSTALL_DIR})
