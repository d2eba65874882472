// HDF5 files that are valid HDF5 but no ITOP file: a virtual dataset that maps onto itself (HDF5
// recursed until it crashed), a shape of 2e7 rows in a 1.4 KB file (3.6 GB allocated), chunks
// and compact values stored smaller than their shape says (HDF5 1.10 read past them), a filter
// the reader cannot follow, and a CSV that is /dev/zero. Each is a one-line error naming the
// file and the dataset.
#include "posecast/datasets/itop_reader.h"

#include <hdf5.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "posecast/datasets/csv.h"
#include "posecast/testing/cli_files.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

class ItopReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_itop_reader_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const char* name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(ItopReaderTest, VirtualDatasetIsRefused) {
  const std::string path = Path("vds_labels.h5");
  {
    const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hsize_t dims[3] = {4, 15, 3};
    const hid_t space = H5Screate_simple(3, dims, nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    // the dataset's values are its own values, in this same file
    ASSERT_GE(H5Pset_virtual(dcpl, space, ".", "real_world_coordinates", space), 0);
    const hid_t ds = H5Dcreate2(f, "real_world_coordinates", H5T_IEEE_F32LE, space, H5P_DEFAULT,
                                dcpl, H5P_DEFAULT);
    ASSERT_GE(ds, 0);
    H5Dclose(ds);
    H5Pclose(dcpl);
    H5Sclose(space);
    H5Fclose(f);
  }
  auto rows = ReadItopJointRows(path);
  ASSERT_FALSE(rows.ok());
  EXPECT_EQ(rows.status().message(),
            path +
                ": 'real_world_coordinates' is a virtual dataset; expected its values stored "
                "in this file");
}

TEST_F(ItopReaderTest, ShapeFarLargerThanTheStoredValuesIsRefused) {
  const std::string path = Path("huge_labels.h5");
  {
    const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hsize_t dims[3] = {20000000, 15, 3};
    const hid_t space = H5Screate_simple(3, dims, nullptr);
    // contiguous, allocated late and never written: the file stays about 1.4 KB
    const hid_t ds = H5Dcreate2(f, "real_world_coordinates", H5T_IEEE_F32LE, space, H5P_DEFAULT,
                                H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(ds, 0);
    H5Dclose(ds);
    H5Sclose(space);
    H5Fclose(f);
  }
  EXPECT_LT(fs::file_size(path), 10000u);
  auto rows = ReadItopJointRows(path);
  ASSERT_FALSE(rows.ok());
  EXPECT_EQ(rows.status().message(),
            path +
                ": 'real_world_coordinates' claims 3600000000 bytes of values but stores 0 in "
                "the file; expected at most 1100 times that");
}

TEST_F(ItopReaderTest, SmallWrittenDatasetIsRead) {
  const std::string path = Path("small_labels.h5");
  std::vector<float> values(2 * 15 * 3);
  for (size_t i = 0; i < values.size(); ++i) values[i] = 0.5f * static_cast<float>(i);
  {
    const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t dims[3] = {2, 15, 3};
    const hid_t space = H5Screate_simple(3, dims, nullptr);
    const hid_t ds = H5Dcreate2(f, "real_world_coordinates", H5T_IEEE_F32LE, space, H5P_DEFAULT,
                                H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
    H5Dclose(ds);
    H5Sclose(space);
    H5Fclose(f);
  }
  auto rows = ReadItopJointRows(path);
  ASSERT_TRUE(rows.ok()) << rows.status().ToString();
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_EQ((*rows)[1][14][2], 0.5f * 89);
}

// rewrites the file at `path` with the first `from` in it replaced by `to` (as long); `from`
// must be there, and only once with `once`
void Replace(const std::string& path, const std::string& from, const std::string& to, bool once) {
  std::string bytes = testing::ReadAll(path);
  const size_t at = bytes.find(from);
  ASSERT_NE(at, std::string::npos);
  if (once) ASSERT_EQ(bytes.find(from, at + 1), std::string::npos);
  ASSERT_EQ(from.size(), to.size());
  bytes.replace(at, from.size(), to);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}
void ReplaceOnce(const std::string& path, const std::string& from, const std::string& to) {
  Replace(path, from, to, true);
}
void ReplaceFirst(const std::string& path, const std::string& from, const std::string& to) {
  Replace(path, from, to, false);
}

// real_world_coordinates of 2 frames, compact or in chunks of one frame through `filters` (HDF5's
// earliest file format, its default: no checksum over the object header); with `enlarge`, the
// layout message's chunk shape (1, 15, 3, element 4) becomes (256, 15, 3, 4) while the chunks
// stay as they were written
void WriteJoints(const std::string& path, H5D_layout_t layout,
                 const std::vector<H5Z_filter_t>& filters, bool enlarge) {
  {
    const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t dims[3] = {2, 15, 3}, chunk[3] = {1, 15, 3};
    const hid_t space = H5Screate_simple(3, dims, nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    if (layout == H5D_CHUNKED) H5Pset_chunk(dcpl, 3, chunk);
    if (layout == H5D_COMPACT) H5Pset_layout(dcpl, H5D_COMPACT);
    for (H5Z_filter_t filter : filters) {
      if (filter == H5Z_FILTER_DEFLATE) H5Pset_deflate(dcpl, 6);
      if (filter == H5Z_FILTER_SHUFFLE) H5Pset_shuffle(dcpl);
      if (filter == H5Z_FILTER_FLETCHER32) H5Pset_fletcher32(dcpl);
      if (filter == H5Z_FILTER_NBIT) H5Pset_nbit(dcpl);
    }
    const hid_t ds = H5Dcreate2(f, "real_world_coordinates", H5T_IEEE_F32LE, space, H5P_DEFAULT,
                                dcpl, H5P_DEFAULT);
    std::vector<float> values(2 * 15 * 3);
    for (size_t i = 0; i < values.size(); ++i) values[i] = 0.25f * static_cast<float>(i);
    H5Dwrite(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
    H5Dclose(ds);
    H5Pclose(dcpl);
    H5Sclose(space);
    H5Fclose(f);
  }
  if (!enlarge) return;
  const std::string shape("\x01\0\0\0\x0f\0\0\0\x03\0\0\0\x04\0\0\0", 16);
  std::string enlarged = shape;
  enlarged[0] = 0;
  enlarged[1] = 1;
  ReplaceOnce(path, shape, enlarged);
}

// found by the itop_hdf5 fuzzer (tests/fuzz/corpus/itop_hdf5/regression-chunk-shape-enlarged.h5):
// a chunk shape enlarged in the layout message while the chunks stay stored at their old size.
// HDF5 1.10 then copies a whole chunk out of a buffer of the stored bytes.
TEST_F(ItopReaderTest, ChunkShapeLargerThanItsStoredChunksIsRefused) {
  const std::string path = Path("enlarged_chunks.h5");
  WriteJoints(path, H5D_CHUNKED, {}, true);
  auto rows = ReadItopJointRows(path);
  ASSERT_FALSE(rows.ok());
  EXPECT_EQ(rows.status().message(),
            path +
                ": 'real_world_coordinates' stores its chunk at (0, 0, 0) as 180 bytes; a chunk "
                "takes 46080");
}

// the same through deflate: HDF5 1.10 does not compare the inflated size with the chunk's either
TEST_F(ItopReaderTest, DeflatedChunkSmallerThanItsShapeIsRefused) {
  const std::string path = Path("enlarged_deflated_chunks.h5");
  WriteJoints(path, H5D_CHUNKED, {H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE, H5Z_FILTER_FLETCHER32},
              true);
  auto rows = ReadItopJointRows(path);
  ASSERT_FALSE(rows.ok());
  EXPECT_EQ(rows.status().message(),
            path +
                ": 'real_world_coordinates' stores its chunk at (0, 0, 0) as 180 bytes once "
                "inflated; a chunk takes 46080");
}

TEST_F(ItopReaderTest, ShuffledDeflatedAndChecksummedChunksAreRead) {
  for (const std::vector<H5Z_filter_t>& filters :
       {std::vector<H5Z_filter_t>{H5Z_FILTER_DEFLATE},
        {H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE},
        {H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE, H5Z_FILTER_FLETCHER32},
        {H5Z_FILTER_FLETCHER32}}) {
    const std::string path = Path("filtered.h5");
    WriteJoints(path, H5D_CHUNKED, filters, false);
    auto rows = ReadItopJointRows(path);
    ASSERT_TRUE(rows.ok()) << filters.size() << ": " << rows.status().ToString();
    ASSERT_EQ(rows->size(), 2u);
    EXPECT_EQ((*rows)[1][14][2], 0.25f * 89);
  }
}

TEST_F(ItopReaderTest, FilterPosecastCannotFollowIsRefusedByName) {
  const std::string path = Path("nbit.h5");
  WriteJoints(path, H5D_CHUNKED, {H5Z_FILTER_NBIT}, false);
  auto rows = ReadItopJointRows(path);
  ASSERT_FALSE(rows.ok());
  EXPECT_EQ(rows.status().message(),
            path +
                ": 'real_world_coordinates' is stored through the HDF5 filter 5 ('nbit'); "
                "expected none, or shuffle, deflate and fletcher32");
}

// a compact dataset whose dataspace was enlarged over its stored values: HDF5 1.10 copies the
// dataspace's size out of the header without comparing
TEST_F(ItopReaderTest, CompactDatasetHoldingFewerValuesThanItsShapeIsRefused) {
  const std::string path = Path("enlarged_compact.h5");
  WriteJoints(path, H5D_COMPACT, {}, false);
  // the dataspace's first dimension (2, 15, 3 as 8-byte integers; the maximum shape follows with
  // the same bytes) becomes 4
  std::string dims(24, '\0');
  dims[0] = 2;
  dims[8] = 15;
  dims[16] = 3;
  std::string enlarged = dims;
  enlarged[0] = 4;
  ReplaceFirst(path, dims, enlarged);
  auto rows = ReadItopJointRows(path);
  ASSERT_FALSE(rows.ok());
  EXPECT_EQ(rows.status().message(),
            path +
                ": 'real_world_coordinates' is compact with 360 bytes stored for 180 values of 4 "
                "bytes");
}

TEST_F(ItopReaderTest, CsvThatIsDevZeroIsRefusedByName) {
  const std::string path = Path("zero.csv");
  fs::create_symlink("/dev/zero", path);
  auto csv = ReadCsv(path);
  ASSERT_FALSE(csv.ok());
  EXPECT_EQ(csv.status().message(), path + ": is a character device, expected a regular CSV file");
  auto rows = ReadItopJointRows(path);
  ASSERT_FALSE(rows.ok());
  EXPECT_EQ(rows.status().message(),
            path + ": is a character device, expected a regular HDF5 file");
}

}  // namespace
}  // namespace posecast
