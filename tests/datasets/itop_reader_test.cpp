// HDF5 files that are valid HDF5 but no ITOP file: a virtual dataset that maps onto itself (HDF5
// recursed until it crashed), a shape of 2e7 rows in a 1.4 KB file (3.6 GB allocated), and a
// CSV that is /dev/zero. Each is a one-line error naming the file and the dataset.
#include "posecast/datasets/itop_reader.h"

#include <hdf5.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "posecast/datasets/csv.h"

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
