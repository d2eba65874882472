#include "posecast/core/message_text.h"

#include <cstdio>

namespace posecast {

std::string EscapeForMessage(std::string_view text, size_t max_bytes) {
  std::string out;
  const size_t n = text.size() > max_bytes ? max_bytes : text.size();
  out.reserve(n + 8);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (n < text.size()) out += "...";
  return out;
}

std::string QuoteForMessage(std::string_view text) { return "'" + EscapeForMessage(text) + "'"; }

}  // namespace posecast
