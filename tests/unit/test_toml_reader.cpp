// The reader layer under the three TOML readers (sg/config/toml_reader.hpp):
// one wording, the value's line, both error policies.

#include <gtest/gtest.h>

#include <string>
#include <string_view>

#include "sg/config/toml_reader.hpp"

namespace {

using sg::config::ErrorPolicy;
using sg::config::Range;
using sg::config::ReadError;
using sg::config::TomlReader;

TEST(TomlReader, RangesSayWhatTheyHold) {
  EXPECT_EQ(Range::closed(0, 1).text(), "in [0, 1]");
  EXPECT_EQ((Range{0, 0.01, true, false}).text(), "in (0, 0.01]");
  EXPECT_EQ(Range::above(0).text(), "> 0");
  EXPECT_EQ(Range::at_least(0).text(), ">= 0");
  EXPECT_EQ(Range::closed(1, 1e6).text(true), "in [1, 1000000]");
  EXPECT_TRUE((Range{0, 1, false, true}).contains(0));
  EXPECT_FALSE((Range{0, 1, false, true}).contains(1));
  EXPECT_FALSE(Range::above(0).contains(0));
}

TEST(TomlReader, CollectsEveryErrorInLineOrderWithItsField) {
  TomlReader r("t.toml", ErrorPolicy::kCollect);
  const auto root = r.parse("[a]\nn = \"x\"\ncount = 0\nkind = \"boz\"\nnmae = 1\n");
  ASSERT_TRUE(root.has_value());
  const toml::table& a = *(*root)["a"].as_table();
  EXPECT_FALSE(r.number(*a.get("n"), "a.n").has_value());
  EXPECT_FALSE(r.integer(*a.get("count"), "a.count", Range::closed(1, 99)).has_value());
  constexpr std::string_view kinds[] = {"box", "cone"};
  EXPECT_FALSE(r.choice(*a.get("kind"), "a.kind", "kind", kinds).has_value());
  r.check_keys(a, "a", {"n", "count", "kind", "name"});
  EXPECT_EQ(r.required(a, "a", "size", "a box needs it"), nullptr);
  EXPECT_EQ(r.message(),
            "t.toml:1: a.size: missing: a box needs it\n"
            "t.toml:2: a.n: expected a number, got a string\n"
            "t.toml:3: a.count: expected an integer in [1, 99], got 0\n"
            "t.toml:4: a.kind: unknown kind 'boz' (did you mean 'box'?); expected one of: box, cone\n"
            "t.toml:5: a.nmae: unknown key (did you mean 'name'?); expected one of: n, count, kind, name");
}

TEST(TomlReader, StopsAtTheFirstErrorWhenAsked) {
  TomlReader r("t.toml", ErrorPolicy::kStopAtFirst);
  const auto root = r.parse("x = nan\ny = [1, 2]\n");
  ASSERT_TRUE(root.has_value());
  try {
    (void)r.number(*root->get("x"), "x");
    FAIL() << "no ReadError";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.message, "t.toml:1: x: expected a finite number, got nan");
  }
  EXPECT_THROW((void)r.array(*root->get("y"), "y", 3, "[x, y, z]"), ReadError);
}

TEST(TomlReader, SyntaxErrorsNameLineAndColumn) {
  TomlReader r("t.toml", ErrorPolicy::kCollect);
  EXPECT_FALSE(r.parse("a = 1\nb = = 2\n").has_value());
  EXPECT_EQ(r.message().rfind("t.toml:2:5: TOML syntax error: ", 0), 0u) << r.message();
}

TEST(TomlReader, AMissingFileIsNamed) {
  const auto text = sg::config::read_toml_file("/nonexistent/x.toml", "the map");
  ASSERT_FALSE(text);
  EXPECT_EQ(text.error().message.rfind("/nonexistent/x.toml: cannot open the map (", 0), 0u) << text.error().message;
}

}  // namespace
