// User text (a YAML key, a value, a file name) quoted in an error message: bytes that a
// terminal would act on instead of showing are written as escapes, so a message is one line
// and says what the file holds.
#pragma once

#include <string>
#include <string_view>

namespace posecast {

/// `text` with every control byte (0x00-0x1f, 0x7f) as an escape: \n, \r, \t, or \xNN (two
/// lowercase hex digits); a backslash stays as it is, bytes from 0x80 (UTF-8) too. Text longer
/// than `max_bytes` is cut there and ends with "...".
std::string EscapeForMessage(std::string_view text, size_t max_bytes = 200);

/// EscapeForMessage(text) in single quotes, e.g. 'ke\x1by' for "ke\x1by".
std::string QuoteForMessage(std::string_view text);

}  // namespace posecast
