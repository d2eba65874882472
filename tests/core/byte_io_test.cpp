#include "posecast/core/byte_io.h"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

namespace posecast {
namespace {

TEST(ByteIo, IntegersAreLittleEndianWhateverTheHost) {
  ByteWriter w;
  w.U32(0x01020304u);
  w.U64(0x0a0b0c0d0e0f1011ull);
  w.I32(-2);
  w.U8(0xff);
  const std::string expected("\x04\x03\x02\x01\x11\x10\x0f\x0e\x0d\x0c\x0b\x0a\xfe\xff\xff\xff\xff",
                             17);
  EXPECT_EQ(w.bytes(), expected);
}

TEST(ByteIo, FloatsAreTheirIeeeBitPatternLittleEndian) {
  ByteWriter w;
  w.F32(1.0f);  // 0x3f800000
  w.F64(-2.0);  // 0xc000000000000000
  EXPECT_EQ(w.bytes(), std::string("\x00\x00\x80\x3f\x00\x00\x00\x00\x00\x00\x00\xc0", 12));
}

TEST(ByteIo, RoundTripsEveryType) {
  ByteWriter w;
  w.Str("héllo");
  w.U8(7);
  w.I32(std::numeric_limits<int32_t>::min());
  w.U64(std::numeric_limits<uint64_t>::max());
  w.F64(std::nan(""));
  const float fs[3] = {0.5f, -0.0f, 3.25e-7f};
  w.F32Array(fs, 3);
  ByteReader r(w.bytes(), 0, "t");
  EXPECT_EQ(r.Str("s"), "héllo");
  EXPECT_EQ(r.U8("u8"), 7);
  EXPECT_EQ(r.I32("i32"), std::numeric_limits<int32_t>::min());
  EXPECT_EQ(r.U64("u64"), std::numeric_limits<uint64_t>::max());
  EXPECT_TRUE(std::isnan(r.F64("f64")));
  float back[3];
  ASSERT_TRUE(r.F32Array(back, 3, "floats"));
  EXPECT_EQ(back[0], 0.5f);
  EXPECT_TRUE(std::signbit(back[1]));
  EXPECT_EQ(back[2], 3.25e-7f);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.at_end());
}

TEST(ByteIo, ReadingPastTheEndFailsOnceAndNamesTheField) {
  ByteWriter w;
  w.U32(5);  // a string of 5 bytes announced, 2 given
  w.Raw("ab");
  ByteReader r(w.bytes(), 0, "model.bin");
  EXPECT_EQ(r.Str("the feature name"), "");
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(
      r.error(),
      "model.bin: payload ends inside the feature name at byte 4 (needs 5 more bytes, 2 left)");
  // later reads return zeros and keep the first error
  EXPECT_EQ(r.U64("later"), 0u);
  EXPECT_NE(r.error().find("the feature name"), std::string::npos);
}

TEST(ByteIo, HugeArrayCountsDoNotOverflow) {
  ByteWriter w;
  w.U32(1);
  ByteReader r(w.bytes(), 0, "f");
  float out[1];
  EXPECT_FALSE(r.F32Array(out, std::numeric_limits<uint64_t>::max() / 2, "the features"));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.pos(), 0u);
}

}  // namespace
}  // namespace posecast
