# posecast_module(NAME DEPS <targets...>): one folder, one library. Public headers live in
# NAME/include/posecast/NAME/, sources in NAME/src/*.cpp.
function(posecast_module name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  if(NOT sources)
    # a module whose code has not landed yet is a header-only interface
    add_library(posecast_${name} INTERFACE)
    target_include_directories(posecast_${name} INTERFACE
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(posecast_${name} INTERFACE ${ARG_DEPS})
    add_library(posecast::${name} ALIAS posecast_${name})
    return()
  endif()
  add_library(posecast_${name} STATIC ${sources})
  add_library(posecast::${name} ALIAS posecast_${name})
  target_include_directories(posecast_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(posecast_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# posecast_test(MODULE NAME LIBS <targets...>): tests/MODULE/NAME_test.cpp as a GoogleTest
# executable registered with CTest.
function(posecast_test module name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  set(target ${module}_${name}_test)
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/${name}_test.cpp)
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE
    POSECAST_TESTDATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/testdata"
    POSECAST_TEST_DATA_DIR="${POSECAST_SOURCE_DATA_DIR}")
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "POSECAST_DATA_DIR=${POSECAST_SOURCE_DATA_DIR}")
endfunction()
