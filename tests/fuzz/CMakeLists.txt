# libFuzzer targets, one per reader of a user's file (POSECAST_FUZZ; clang, ASan and UBSan). Each
# `<name>_fuzz` feeds its reader the fuzzer's bytes, in memory where the reader has a parse
# function, else as a file under /dev/shm (fuzz_file.h). corpus/<name>/ holds its seeds and every
# input that once found a fault; the CTest test fuzz.<name> replays them, so each sanitizer run
# of the suite checks the regressions. scripts/fuzz runs the fuzzers themselves.
set(fuzz_corpus_dir ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

# posecast_fuzz_target(NAME LIBS <targets...>): NAME_fuzz.cpp as a fuzzer, and its corpus test
function(posecast_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "LIBS;SOURCES" ${ARGN})
  set(target ${name}_fuzz)
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzz.cpp ${ARG_SOURCES})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE ${ARG_LIBS})
  # scripts/fuzz finds the fuzzers here
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  # -runs=0: run every corpus file once and stop (nothing is written into the corpus)
  add_test(NAME fuzz.${name}
    COMMAND ${target} -runs=0 -rss_limit_mb=2048 -timeout=60 ${fuzz_corpus_dir}/${name})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 600
    ENVIRONMENT "POSECAST_DATA_DIR=${POSECAST_SOURCE_DATA_DIR}")
endfunction()

posecast_fuzz_target(bvh LIBS posecast::bodies)
posecast_fuzz_target(joint_map LIBS posecast::bodies)
posecast_fuzz_target(scenario LIBS posecast::scenarios)
posecast_fuzz_target(sensor_preset LIBS posecast::renderer)
posecast_fuzz_target(model LIBS posecast::estimators)
posecast_fuzz_target(png LIBS posecast::datasets)
posecast_fuzz_target(camera_json LIBS posecast::datasets)
posecast_fuzz_target(predictions_csv LIBS posecast::experiments)
posecast_fuzz_target(itop_hdf5 LIBS posecast::datasets)
# the target sets HDF5's free-list limits itself
find_package(HDF5 REQUIRED COMPONENTS C)
target_include_directories(itop_hdf5_fuzz SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(itop_hdf5_fuzz PRIVATE ${HDF5_LIBRARIES})
posecast_fuzz_target(journal LIBS posecast::datasets)
posecast_fuzz_target(view_model LIBS posecast::viewpoint)
# the plug-in's configuration parser is private to the shared library: its source is built in
posecast_fuzz_target(plugin_config LIBS posecast::scenarios
  SOURCES ${PROJECT_SOURCE_DIR}/plugin/src/config.cpp)
target_include_directories(plugin_config_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/plugin/src
  ${PROJECT_SOURCE_DIR}/plugin/include)

# every fuzzer, for `ninja fuzzers` (scripts/fuzz builds them this way)
add_custom_target(fuzzers DEPENDS bvh_fuzz joint_map_fuzz scenario_fuzz sensor_preset_fuzz
  model_fuzz png_fuzz camera_json_fuzz predictions_csv_fuzz itop_hdf5_fuzz journal_fuzz
  view_model_fuzz plugin_config_fuzz)
