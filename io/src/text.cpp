#include "sg/io/text.hpp"

#include "sg/pose.hpp"

namespace sg::io {

std::string printable(std::string_view text) {
  if (printable_utf8(text) && text.find('\\') == std::string_view::npos) return std::string(text);
  std::string out;
  out.reserve(text.size() + 8);
  std::size_t i = 0;
  while (i < text.size()) {
    // The longest printable UTF-8 sequence starting here (1 to 4 bytes).
    std::size_t n = 0;
    for (std::size_t len = 1; len <= 4 && i + len <= text.size(); ++len) {
      if (printable_utf8(text.substr(i, len))) {
        n = len;
        break;
      }
    }
    if (n == 1 && text[i] == '\\') {
      out += "\\\\";
    } else if (n > 0) {
      out.append(text.substr(i, n));
    } else {
      constexpr const char* kHex = "0123456789ABCDEF";
      const auto byte = static_cast<unsigned char>(text[i]);
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 0xF];
      n = 1;
    }
    i += n;
  }
  return out;
}

}  // namespace sg::io
