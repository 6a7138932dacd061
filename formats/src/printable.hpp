// Internal to formats/: text from a file made safe for a one-line error message.
#pragma once
#include <string>
#include <string_view>

namespace fg::detail {

// Printable ASCII as is, every other byte as \xNN; at most `limit` bytes of input, then "...".
inline std::string printable(std::string_view s, std::size_t limit = 200) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  std::size_t n = 0;
  for (unsigned char ch : s) {
    if (n++ >= limit) {
      out += "...";
      break;
    }
    if (ch >= 0x20 && ch < 0x7f) {
      out += static_cast<char>(ch);
    } else {
      out += "\\x";
      out += hex[ch >> 4];
      out += hex[ch & 15];
    }
  }
  return out;
}

}  // namespace fg::detail
