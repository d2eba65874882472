# tests of the posecast command line
# `posecast generate` takes its frames through the ABI and writes the library's bytes
posecast_test(cli generate LIBS posecast::datasets posecast::testing)
target_compile_definitions(cli_generate_test PRIVATE POSECAST_PLUGIN_FILE="$<TARGET_FILE:posecast_plugin>"
  POSECAST_CLI="$<TARGET_FILE:posecast>")
add_dependencies(cli_generate_test posecast posecast_plugin)
# sharded generation as concurrent processes, merged by the CLI
posecast_test(cli shard LIBS posecast::testing)
target_compile_definitions(cli_shard_test PRIVATE POSECAST_PLUGIN_FILE="$<TARGET_FILE:posecast_plugin>"
  POSECAST_CLI="$<TARGET_FILE:posecast>")
add_dependencies(cli_shard_test posecast posecast_plugin)
# the CI user's loop: generate, train, estimate --sequence, score --max-zeta1
posecast_test(cli ci_loop LIBS posecast::renderer posecast::testing)
target_compile_definitions(cli_ci_loop_test PRIVATE POSECAST_PLUGIN_FILE="$<TARGET_FILE:posecast_plugin>"
  POSECAST_CLI="$<TARGET_FILE:posecast>")
add_dependencies(cli_ci_loop_test posecast posecast_plugin)
# same bytes from run to run, killed runs resumed without leftovers, outputs checked first
posecast_test(cli outputs LIBS posecast::testing)
target_compile_definitions(cli_outputs_test PRIVATE POSECAST_PLUGIN_FILE="$<TARGET_FILE:posecast_plugin>"
  POSECAST_CLI="$<TARGET_FILE:posecast>")
add_dependencies(cli_outputs_test posecast posecast_plugin)
# a user's own data: --data, POSECAST_DATA_PATH and the user's folder before the shipped data
posecast_test(cli user_data LIBS posecast::testing)
target_compile_definitions(cli_user_data_test PRIVATE POSECAST_CLI="$<TARGET_FILE:posecast>")
add_dependencies(cli_user_data_test posecast posecast_plugin)
# plugin info names each capability bit, and prints the unknown ones in hex
posecast_test(cli plugin_info)
target_compile_definitions(cli_plugin_info_test PRIVATE POSECAST_CLI="$<TARGET_FILE:posecast>"
  FAKE_CAPS_PLUGIN="$<TARGET_FILE:fake_caps>")
add_dependencies(cli_plugin_info_test posecast posecast_plugin fake_caps)
# an allocation failure under a lowered RLIMIT_AS: "out of memory: ...", exit 1, no file left
posecast_test(cli out_of_memory LIBS posecast::testing)
target_compile_definitions(cli_out_of_memory_test PRIVATE POSECAST_CLI="$<TARGET_FILE:posecast>")
add_dependencies(cli_out_of_memory_test posecast posecast_plugin)
# `posecast sensor`: a preset's wall noise against distance
posecast_test(cli sensor LIBS posecast::testing)
target_compile_definitions(cli_sensor_test PRIVATE POSECAST_CLI="$<TARGET_FILE:posecast>")
add_dependencies(cli_sensor_test posecast)
