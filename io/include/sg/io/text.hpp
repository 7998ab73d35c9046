// Strings that came from outside (a DDS sample, a log line) made safe to
// print: every tool that shows a received name in text uses this, so that no
// byte a peer sent can break a terminal, a line-oriented log or a parser of
// the output. (JSON output escapes by itself: graph_format.hpp.)
#pragma once

#include <string>
#include <string_view>

namespace sg::io {

// `text` where it is printable UTF-8 (sg::printable_utf8), else the same
// with every byte of an invalid sequence and every control character
// written as \xNN (and a backslash as \\), so that nothing is lost and the
// result is printable UTF-8.
std::string printable(std::string_view text);

}  // namespace sg::io
