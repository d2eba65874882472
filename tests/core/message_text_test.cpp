#include "posecast/core/message_text.h"

#include <string>

#include <gtest/gtest.h>

namespace posecast {
namespace {

TEST(MessageText, ControlBytesBecomeEscapes) {
  EXPECT_EQ(EscapeForMessage("plain key_1"), "plain key_1");
  EXPECT_EQ(EscapeForMessage("a\nb\rc\td"), "a\\nb\\rc\\td");
  EXPECT_EQ(EscapeForMessage(std::string("ke\x1b[31my\x7f", 9)), "ke\\x1b[31my\\x7f");
  EXPECT_EQ(EscapeForMessage(std::string("nul\0end", 7)), "nul\\x00end");
  // backslashes and UTF-8 are kept as written
  EXPECT_EQ(EscapeForMessage("C:\\dir \xc3\xa9t\xc3\xa9"), "C:\\dir \xc3\xa9t\xc3\xa9");
  EXPECT_EQ(QuoteForMessage("x\x01"), "'x\\x01'");
}

TEST(MessageText, LongTextIsCut) {
  const std::string long_text(500, 'k');
  const std::string e = EscapeForMessage(long_text);
  EXPECT_EQ(e, std::string(200, 'k') + "...");
  EXPECT_EQ(EscapeForMessage("abcdef", 3), "abc...");
  EXPECT_EQ(EscapeForMessage("abc", 3), "abc");
}

}  // namespace
}  // namespace posecast
