# datasets on disk: the sequence writer, the ITOP writer, the generator, and the Dataset reader
# of everything they write
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3 REQUIRED)
# libpng for the depth and label images (png_encoder.cpp)
find_package(PNG REQUIRED)
# zlib to inflate a deflated HDF5 chunk once before HDF5 reads it (hdf5_chunks.cpp)
find_package(ZLIB REQUIRED)
posecast_module(datasets DEPS posecast::scenarios posecast::renderer
  PRIVATE_DEPS nlohmann_json::nlohmann_json PNG::PNG ZLIB::ZLIB)

# HDF5's C API, privately: no HDF5 type appears in a public header
target_include_directories(posecast_datasets PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(posecast_datasets PRIVATE ${HDF5_C_DEFINITIONS} ${HDF5_DEFINITIONS})
target_link_libraries(posecast_datasets PRIVATE ${HDF5_C_LIBRARIES})
