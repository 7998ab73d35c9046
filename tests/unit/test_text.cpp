// Names from outside: what sg takes (printable UTF-8) and how it shows the
// rest (escaped, nothing lost).

#include <gtest/gtest.h>

#include "sg/io/text.hpp"
#include "sg/pose.hpp"

namespace sg {
namespace {

TEST(PrintableUtf8, TakesTextInAnyScriptAndRefusesBrokenOrControlBytes) {
  for (const char* ok : {"cube_1", "", "Würfel_1", "立方体", "κύβος", "cube 1", "emoji_\xF0\x9F\x98\x80"}) {
    EXPECT_TRUE(printable_utf8(ok)) << ok;
  }
  const std::string bad[] = {
      "cube\n1",          "tab\there",          std::string("nul\0x", 5), "del\x7f",
      "\xff",             "\xc3",               "\xc0\xaf" /* overlong '/' */, "\xed\xa0\x80" /* surrogate */,
      "\xf4\x90\x80\x80" /* > U+10FFFF */,      "\xc2\x85" /* C1 NEL */, "\x1b[31mred",
      "\x80 continuation first"};
  for (const std::string& b : bad) EXPECT_FALSE(printable_utf8(b)) << io::printable(b);
}

// Where a text from outside (a plugin's explanation) is cut to stay UTF-8:
// whole characters, by the same reading as printable_utf8.
TEST(Utf8Prefix, KeepsWholeWellFormedCharactersOnly) {
  EXPECT_EQ(utf8_prefix("gap 12 mm \u2264 5 mm"), std::string("gap 12 mm \u2264 5 mm").size());
  EXPECT_EQ(utf8_prefix("10\xC2\xB0"), 4u);             // "10°" whole
  EXPECT_EQ(utf8_prefix("10\xC2"), 2u);                  // a "°" cut short
  EXPECT_EQ(utf8_prefix("ab\xC0\xAF" "cd"), 2u);           // an overlong '/'
  EXPECT_EQ(utf8_prefix("ab\xED\xA0\x80"), 2u);        // a surrogate
  EXPECT_EQ(utf8_prefix("a\x80"), 1u);                   // a continuation byte first
  EXPECT_EQ(utf8_prefix(std::string_view("a\tb", 3)), 3u);  // controls are characters here
  EXPECT_EQ(utf8_prefix(""), 0u);
}

TEST(Printable, EscapesWhatIsNotPrintableAndKeepsTheRest) {
  EXPECT_EQ(io::printable("cube_1"), "cube_1");
  EXPECT_EQ(io::printable("Würfel"), "Würfel");
  EXPECT_EQ(io::printable("a\xff" "b"), "a\\xFFb");
  EXPECT_EQ(io::printable("a\nb"), "a\\x0Ab");
  EXPECT_EQ(io::printable("back\\slash"), "back\\\\slash") << "so an escape cannot be forged";
  EXPECT_EQ(io::printable("\xc3"), "\\xC3");
  for (int c = 0; c < 256; ++c) {
    const std::string one(1, static_cast<char>(c));
    EXPECT_TRUE(printable_utf8(io::printable(one))) << c;
  }
}

TEST(PrintableUtf8, ASampleWithABrokenIdOrTypeIsRefused) {
  PoseSample s{"cube\x01", "cube", {0, 0, 0}, {0, 0, 0, 1}, -1};
  EXPECT_EQ(validate_sample(s), SampleError::kBadText);
  s.id = "cube_1";
  s.type = "cu\xffwbe";
  EXPECT_EQ(validate_sample(s), SampleError::kBadText);
  s.type = "cube";
  EXPECT_EQ(validate_sample(s), SampleError::kOk);
}

}  // namespace
}  // namespace sg
