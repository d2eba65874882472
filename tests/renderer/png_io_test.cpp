// PNG files: exact 16-bit round trips, deterministic bytes, atomic writes, clear errors.
#include "posecast/renderer/png_io.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

namespace posecast {
namespace {

namespace fs = std::filesystem;

class PngIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("posecast_png_io_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string Bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  fs::path dir_;
};

Gray16Image Ramp16(int w, int h) {
  Gray16Image image;
  image.width = w;
  image.height = h;
  image.pixels.resize(static_cast<size_t>(w) * h);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    image.pixels[i] = static_cast<uint16_t>((i * 2654435761u) >> 7);  // all byte patterns
  }
  image.pixels[0] = 0;
  image.pixels[1] = 65535;
  image.pixels[2] = 256;
  image.pixels[3] = 1;
  return image;
}

TEST_F(PngIoTest, Gray16RoundTripIsExact) {
  const Gray16Image image = Ramp16(176, 144);
  ASSERT_TRUE(WritePngGray16(Path("depth.png"), image).ok());
  auto back = ReadPngGray16(Path("depth.png"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->width, 176);
  EXPECT_EQ(back->height, 144);
  EXPECT_EQ(back->pixels, image.pixels);
}

TEST_F(PngIoTest, Gray8RoundTripIsExactAndOtherKindsAreRefused) {
  std::vector<uint8_t> labels(7 * 5);
  for (size_t i = 0; i < labels.size(); ++i) labels[i] = static_cast<uint8_t>(i * 37 % 15);
  ASSERT_TRUE(WritePngGray8(Path("labels.png"), 7, 5, labels).ok());
  auto back = ReadPngGray8(Path("labels.png"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->width, 7);
  EXPECT_EQ(back->height, 5);
  EXPECT_EQ(back->pixels, labels);
  ASSERT_TRUE(WritePngGray16(Path("depth.png"), Ramp16(7, 5)).ok());
  auto wrong = ReadPngGray8(Path("depth.png"));
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find("expected an 8-bit grayscale PNG, found bit depth 16"),
            std::string::npos)
      << wrong.status().message();
}

TEST_F(PngIoTest, RgbRoundTripAndDeterministicBytes) {
  RgbImage image(37, 11);
  for (size_t i = 0; i < image.rgb.size(); ++i) image.rgb[i] = static_cast<uint8_t>(i * 7 + 3);
  ASSERT_TRUE(WritePngRgb8(Path("a.png"), image).ok());
  ASSERT_TRUE(WritePngRgb8(Path("b.png"), image).ok());
  auto back = ReadPngRgb8(Path("a.png"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->width, 37);
  EXPECT_EQ(back->height, 11);
  EXPECT_EQ(back->rgb, image.rgb);
  EXPECT_EQ(Bytes(Path("a.png")), Bytes(Path("b.png")));
  // no temporary file is left behind
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) files += entry.is_regular_file();
  EXPECT_EQ(files, 2);
}

TEST_F(PngIoTest, OverwritesAtomically) {
  RgbImage red(4, 4, 255, 0, 0), blue(8, 2, 0, 0, 255);
  ASSERT_TRUE(WritePngRgb8(Path("x.png"), red).ok());
  ASSERT_TRUE(WritePngRgb8(Path("x.png"), blue).ok());
  auto back = ReadPngRgb8(Path("x.png"));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->rgb, blue.rgb);
  // a failed write keeps the old file whole
  RgbImage broken = blue;
  broken.rgb.pop_back();
  EXPECT_FALSE(WritePngRgb8(Path("x.png"), broken).ok());
  back = ReadPngRgb8(Path("x.png"));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->rgb, blue.rgb);
}

TEST_F(PngIoTest, ErrorsNameTheFile) {
  const std::string missing_dir = Path("no/such/dir/d.png");
  Status s = WritePngGray16(missing_dir, Ramp16(4, 4));
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find(missing_dir), std::string::npos) << s.message();

  auto missing = ReadPngRgb8(Path("absent.png"));
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("absent.png"), std::string::npos);

  std::ofstream(Path("text.png")) << "not a png at all";
  auto text = ReadPngGray16(Path("text.png"));
  EXPECT_EQ(text.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(text.status().message().find("text.png"), std::string::npos);

  ASSERT_TRUE(WritePngRgb8(Path("rgb.png"), RgbImage(3, 3, 1, 2, 3)).ok());
  auto wrong = ReadPngGray16(Path("rgb.png"));
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find("16-bit grayscale"), std::string::npos)
      << wrong.status().message();
  ASSERT_TRUE(WritePngGray16(Path("g16.png"), Ramp16(3, 3)).ok());
  EXPECT_FALSE(ReadPngRgb8(Path("g16.png")).ok());

  // a truncated file is an error, not a crash
  const std::string whole = Bytes(Path("g16.png"));
  std::ofstream(Path("cut.png"), std::ios::binary) << whole.substr(0, whole.size() / 2);
  auto cut = ReadPngGray16(Path("cut.png"));
  EXPECT_FALSE(cut.ok());
  EXPECT_NE(cut.status().message().find("cut.png"), std::string::npos);

  Gray16Image empty;
  EXPECT_EQ(WritePngGray16(Path("e.png"), empty).code(), StatusCode::kInvalidArgument);
}

// one PNG chunk: big-endian length, type, data, CRC-32 of type and data
std::string PngChunk(const std::string& type, const std::string& data) {
  auto be32 = [](uint32_t v) {
    return std::string{static_cast<char>(v >> 24), static_cast<char>(v >> 16),
                       static_cast<char>(v >> 8), static_cast<char>(v)};
  };
  uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char c : type + data) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return be32(static_cast<uint32_t>(data.size())) + type + data + be32(crc ^ 0xFFFFFFFFu);
}

TEST_F(PngIoTest, HugeHeaderIsAnErrorNotAnAllocation) {
  // a valid 1000000 x 1000000 16-bit grey header (libpng's own size limit) over a few bytes
  // of image data: decoding it would need 2 TB
  const std::string ihdr = {0, 0x0F, 0x42, 0x40, 0, 0x0F, 0x42, 0x40, 16, 0, 0, 0, 0};
  const std::string idat = {
      0x78, 0x01, 0x01, 0x01, 0x00, static_cast<char>(0xFE), static_cast<char>(0xFF),
      0x00, 0x00, 0x01, 0x00, 0x01};
  std::ofstream(Path("huge.png"), std::ios::binary)
      << std::string("\x89PNG\r\n\x1a\n", 8) << PngChunk("IHDR", ihdr) << PngChunk("IDAT", idat)
      << PngChunk("IEND", "");
  auto huge = ReadPngGray16(Path("huge.png"));
  ASSERT_FALSE(huge.ok());
  EXPECT_EQ(huge.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(huge.status().message().find("huge.png"), std::string::npos);
  EXPECT_NE(huge.status().message().find("1000000x1000000"), std::string::npos)
      << huge.status().message();
  EXPECT_FALSE(ReadPngRgb8(Path("huge.png")).ok());
}

TEST(DepthToMillimetresTest, RoundsAndRejectsWhatDoesNotFit) {
  const std::vector<float> depth = {0.f,  2.0f, 1.2344f,       1.2346f,
                                    -1.f, 70.f, std::nanf(""), 65.535f};
  auto mm = DepthToMillimetres(4, 2, depth);
  ASSERT_TRUE(mm.ok());
  EXPECT_EQ(mm->pixels, (std::vector<uint16_t>{0, 2000, 1234, 1235, 0, 0, 0, 65535}));
  EXPECT_FALSE(DepthToMillimetres(3, 2, depth).ok());
}

}  // namespace
}  // namespace posecast
