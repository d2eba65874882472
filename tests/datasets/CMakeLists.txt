# tests of posecast::datasets
find_package(PNG REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
posecast_test(datasets dataset_writer LIBS posecast::datasets PNG::PNG)
posecast_test(datasets itop_writer LIBS posecast::datasets)
# itop_writer_test reads the files back with HDF5's C API
target_include_directories(datasets_itop_writer_test PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(datasets_itop_writer_test PRIVATE ${HDF5_C_LIBRARIES})
posecast_test(datasets dataset LIBS posecast::datasets)
posecast_test(datasets generator LIBS posecast::datasets)
posecast_test(datasets png_encoder LIBS posecast::datasets)
# the occlusion outputs: the summary, and the writer's and reader's occlusion fields
find_package(nlohmann_json 3 REQUIRED)
posecast_test(datasets occlusion_summary LIBS posecast::datasets nlohmann_json::nlohmann_json)
posecast_test(datasets occlusion_outputs LIBS posecast::datasets nlohmann_json::nlohmann_json)
posecast_test(datasets occlusion_generator LIBS posecast::datasets nlohmann_json::nlohmann_json)
# sharded generation: the partition, and merged parts against a single run byte for byte
posecast_test(datasets shards LIBS posecast::datasets)
# a full disk (a small tmpfs, when the test may mount one) while the pair is written
posecast_test(datasets itop_writer_full_disk LIBS posecast::datasets)
# HDF5 files that are no ITOP files: virtual datasets, shapes the file does not store
posecast_test(datasets itop_reader LIBS posecast::datasets posecast::testing)
target_include_directories(datasets_itop_reader_test PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(datasets_itop_reader_test PRIVATE ${HDF5_C_LIBRARIES})
