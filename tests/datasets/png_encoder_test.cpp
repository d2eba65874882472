#include "posecast/datasets/png_encoder.h"

#include <unistd.h>

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "posecast/renderer/png_io.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// a depth-like ramp with noise-like jumps and a label image with a few regions
Gray16Image Depth() {
  Gray16Image d;
  d.width = 37;
  d.height = 23;
  for (int i = 0; i < d.width * d.height; ++i)
    d.pixels.push_back(i % 11 == 0 ? 0 : static_cast<uint16_t>(2000 + i * 7 + (i * 7919) % 13));
  return d;
}

std::vector<uint8_t> Labels(int n) {
  std::vector<uint8_t> l;
  for (int i = 0; i < n; ++i) l.push_back(static_cast<uint8_t>((i / 40) % 15));
  return l;
}

class PngEncoderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_pngenc_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(PngEncoderTest, LevelSixWithAllFiltersWritesPngIosBytes) {
  PngEncodeOptions o;
  o.level = 6;
  o.filters = PngFilters::kAll;
  PngEncoder enc = *PngEncoder::Create(o);
  const Gray16Image d = Depth();
  ASSERT_TRUE(enc.EncodeGray16(d.width, d.height, d.pixels).ok());
  ASSERT_TRUE(WritePngGray16((dir_ / "io16.png").string(), d).ok());
  const std::string io16 = ReadAll(dir_ / "io16.png");
  ASSERT_EQ(io16.size(), enc.bytes().size());
  EXPECT_EQ(std::memcmp(io16.data(), enc.bytes().data(), io16.size()), 0);
  const std::vector<uint8_t> labels = Labels(d.width * d.height);
  ASSERT_TRUE(enc.EncodeGray8(d.width, d.height, labels).ok());
  ASSERT_TRUE(WritePngGray8((dir_ / "io8.png").string(), d.width, d.height, labels).ok());
  const std::string io8 = ReadAll(dir_ / "io8.png");
  ASSERT_EQ(io8.size(), enc.bytes().size());
  EXPECT_EQ(std::memcmp(io8.data(), enc.bytes().data(), io8.size()), 0);
}

TEST_F(PngEncoderTest, EveryLevelAndFilterReadsBackExactly) {
  const Gray16Image d = Depth();
  const std::vector<uint8_t> labels = Labels(d.width * d.height);
  std::vector<uint8_t> rgb;
  for (uint8_t l : labels) rgb.insert(rgb.end(), {l, static_cast<uint8_t>(3 * l), 200});
  size_t stored = 0, smallest = SIZE_MAX;
  for (PngFilters f : {PngFilters::kAll, PngFilters::kNone, PngFilters::kUp, PngFilters::kPaeth}) {
    for (int level = 0; level <= 9; ++level) {
      PngEncodeOptions o;
      o.level = level;
      o.filters = f;
      PngEncoder enc = *PngEncoder::Create(o);
      const std::string tag = std::string(PngFiltersName(f)) + " " + std::to_string(level);
      ASSERT_TRUE(enc.EncodeGray16(d.width, d.height, d.pixels).ok());
      if (level == 0 && f == PngFilters::kNone) stored = enc.bytes().size();
      smallest = std::min(smallest, enc.bytes().size());
      ASSERT_TRUE(enc.WriteFile((dir_ / "d.png").string()).ok());
      auto back = ReadPngGray16((dir_ / "d.png").string());
      ASSERT_TRUE(back.ok()) << tag << ": " << back.status().ToString();
      EXPECT_EQ(back->pixels, d.pixels) << tag;
      ASSERT_TRUE(enc.EncodeGray8(d.width, d.height, labels).ok());
      ASSERT_TRUE(enc.WriteFile((dir_ / "l.png").string()).ok());
      auto lb = ReadPngGray8((dir_ / "l.png").string());
      ASSERT_TRUE(lb.ok()) << tag << ": " << lb.status().ToString();
      EXPECT_EQ(lb->pixels, labels) << tag;
      ASSERT_TRUE(enc.EncodeRgb8(d.width, d.height, rgb).ok());
      ASSERT_TRUE(enc.WriteFile((dir_ / "c.png").string()).ok());
      auto cb = ReadPngRgb8((dir_ / "c.png").string());
      ASSERT_TRUE(cb.ok()) << tag << ": " << cb.status().ToString();
      EXPECT_EQ(cb->rgb, rgb) << tag;
    }
  }
  // level 0 stores: more than the raw samples; compression makes it smaller
  EXPECT_GT(stored, 2u * d.pixels.size());
  EXPECT_LT(smallest, stored / 2);
  // nothing is left beside the files
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST_F(PngEncoderTest, RefusesBadLevelsAndSizes) {
  PngEncodeOptions o;
  o.level = -1;
  auto bad = PngEncoder::Create(o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("'level' must be in [0, 9], got -1"), std::string::npos);
  PngEncoder enc = *PngEncoder::Create();
  const Status s = enc.EncodeGray8(4, 3, std::vector<uint8_t>(11));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("expected 12 values for a 4x3 image, got 11"), std::string::npos)
      << s.ToString();
  EXPECT_FALSE(enc.EncodeRgb8(0, 3, {}).ok());
  ASSERT_TRUE(enc.EncodeGray8(4, 3, std::vector<uint8_t>(12, 1)).ok());
  const Status w = enc.WriteFile((dir_ / "no_such_folder" / "x.png").string());
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.message().find("no_such_folder/x.png"), std::string::npos) << w.ToString();
}

}  // namespace
}  // namespace posecast
