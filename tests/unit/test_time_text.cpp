// Times as text (io/include/sg/io/time_text.hpp): a number's exact text into
// integer nanoseconds and back, so that an epoch-stamped log (t ~ 1.7e9 s,
// where doubles are 2.4e-7 s apart) is treated as exactly as one at 0.

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "sg/io/time_text.hpp"

namespace sg::io {
namespace {

constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();

struct Good {
  const char* text;
  std::int64_t ns;
  TimeTextStatus status;
};

void expect_parses(const Good& g, int unit_digits = kSecondsDigits) {
  const ParsedTime t = parse_time_ns(g.text, unit_digits);
  EXPECT_TRUE(t.ok()) << g.text << ": " << describe(t.status);
  EXPECT_EQ(t.ns, g.ns) << g.text;
  EXPECT_EQ(t.status, g.status) << g.text;
}

TEST(TimeText, ParsesIntegerFractionSignAndExponentExactly) {
  constexpr auto kExact = TimeTextStatus::kExact;
  const Good cases[] = {
      {"0", 0, kExact},
      {"-0", 0, kExact},
      {"0.0", 0, kExact},
      {"1.25", 1'250'000'000, kExact},
      {"1700000000.123456789", 1'700'000'000'123'456'789, kExact},
      {"1700000000", 1'700'000'000'000'000'000, kExact},
      {"-1699999999.9999999", -1'699'999'999'999'999'900, kExact},
      {"+2", 2'000'000'000, kExact},
      {".5", 500'000'000, kExact},
      {"5.", 5'000'000'000, kExact},
      {"000001.500", 1'500'000'000, kExact},
      {"0.000000001", 1, kExact},
      {"1.7e9", 1'700'000'000'000'000'000, kExact},
      {"1.7E+9", 1'700'000'000'000'000'000, kExact},
      {"17e-1", 1'700'000'000, kExact},
      {"1e-9", 1, kExact},
      {"-2.5e-3", -2'500'000, kExact},
      {"1700000000123456789e-9", 1'700'000'000'123'456'789, kExact},
      {"0.0000000000000000000017e21", 1'700'000'000, kExact},
      {"0e999999999999999999999", 0, kExact},
  };
  for (const Good& g : cases) expect_parses(g);
}

TEST(TimeText, MoreThanNineDecimalsRoundToTheNearestNanosecond) {
  constexpr auto kRounded = TimeTextStatus::kRounded;
  const Good cases[] = {
      {"1700000000.1234567891", 1'700'000'000'123'456'789, kRounded},
      {"1700000000.1234567896", 1'700'000'000'123'456'790, kRounded},
      {"0.0000000005", 1, kRounded},    // a tie: away from zero
      {"-0.0000000005", -1, kRounded},
      {"1.0000000015", 1'000'000'002, kRounded},
      {"0.00000000049999999999", 0, kRounded},
      {"0.30000000000000004", 300'000'000, kRounded},  // as Python's json writes 0.1 + 0.2
      {"123456789e-18", 0, kRounded},
      {"1e-1000000", 0, kRounded},
      {"9.9999999999e-1", 1'000'000'000, kRounded},
  };
  for (const Good& g : cases) expect_parses(g);
}

TEST(TimeText, OtherUnitsShiftThePoint) {
  expect_parses({"1700000000123.456789", 1'700'000'000'123'456'789, TimeTextStatus::kExact}, kMillisecondsDigits);
  expect_parses({"10", 10'000'000, TimeTextStatus::kExact}, kMillisecondsDigits);
  expect_parses({"0.0000005", 1, TimeTextStatus::kRounded}, kMillisecondsDigits);
  expect_parses({"1.7e12", 1'700'000'000'000'000'000, TimeTextStatus::kExact}, kMillisecondsDigits);
}

TEST(TimeText, TheInt64RangeIsKeptToItsLastNanosecond) {
  expect_parses({"9223372036.854775807", kMax, TimeTextStatus::kExact});
  expect_parses({"-9223372036.854775808", kMin, TimeTextStatus::kExact});
  expect_parses({"9223372036854775807e-9", kMax, TimeTextStatus::kExact});
  for (const char* text : {"9223372036.854775808", "-9223372036.854775809", "9223372036.8547758075", "1e19",
                           "9.3e9", "1e300", "-1e300", "1e99999999999999999999", "123456789012345678901234567890"}) {
    const ParsedTime t = parse_time_ns(text);
    EXPECT_EQ(t.status, TimeTextStatus::kOutOfRange) << text;
    EXPECT_FALSE(t.ok()) << text;
  }
  EXPECT_NE(std::string(describe(TimeTextStatus::kOutOfRange)).find("9223372036.854775807"), std::string::npos);
}

TEST(TimeText, GarbageIsNotANumber) {
  EXPECT_EQ(parse_time_ns("").status, TimeTextStatus::kEmpty);
  for (const char* text : {"abc", "1.2.3", "1e", "1e+", "e5", "--1", "+-1", " 1", "1 ", "0x10", "inf", "-inf",
                           "nan", "NaN", "Infinity", "1,5", ".", "-", "+", "1e5.5", "1_000", "\"1\"", "1s"}) {
    const ParsedTime t = parse_time_ns(text);
    EXPECT_EQ(t.status, TimeTextStatus::kNotANumber) << text;
    EXPECT_FALSE(t.ok()) << text;
  }
  EXPECT_STRNE(describe(TimeTextStatus::kNotANumber), "");
  EXPECT_STRNE(describe(TimeTextStatus::kEmpty), "");
  EXPECT_STREQ(describe(TimeTextStatus::kExact), "");
}

TEST(TimeText, PrintsExactSecondsWithTheFewestDecimals) {
  EXPECT_EQ(exact_seconds_text(0), "0.0");
  EXPECT_EQ(exact_seconds_text(1), "0.000000001");
  EXPECT_EQ(exact_seconds_text(-1), "-0.000000001");
  EXPECT_EQ(exact_seconds_text(1'250'000'000), "1.25");
  EXPECT_EQ(exact_seconds_text(2'000'000'000), "2.0");
  EXPECT_EQ(exact_seconds_text(-500'000'000), "-0.5");
  EXPECT_EQ(exact_seconds_text(1'700'000'000'123'456'789), "1700000000.123456789");
  EXPECT_EQ(exact_seconds_text(1'700'000'000'010'000'000), "1700000000.01");
  EXPECT_EQ(exact_seconds_text(kMax), "9223372036.854775807");
  EXPECT_EQ(exact_seconds_text(kMin), "-9223372036.854775808");
  std::string out = "t=";
  append_exact_seconds(out, 1'010'000'000);
  EXPECT_EQ(out, "t=1.01");
}

TEST(TimeText, PrintsFixedDecimalsRoundedFromTheInteger) {
  EXPECT_EQ(fixed_seconds_text(1'010'000'000, 3), "1.010");
  EXPECT_EQ(fixed_seconds_text(0, 3), "0.000");
  EXPECT_EQ(fixed_seconds_text(1'700'000'000'010'000'000, 3), "1700000000.010");
  EXPECT_EQ(fixed_seconds_text(1'700'000'000'009'500'000, 3), "1700000000.010");  // a tie: away from zero
  EXPECT_EQ(fixed_seconds_text(1'700'000'000'009'499'999, 3), "1700000000.009");
  EXPECT_EQ(fixed_seconds_text(-1'500'000, 3), "-0.002");
  EXPECT_EQ(fixed_seconds_text(-400'000, 3), "0.000") << "no minus on a value that rounds to zero";
  EXPECT_EQ(fixed_seconds_text(1'999'999'999, 0), "2");
  EXPECT_EQ(fixed_seconds_text(1, 9), "0.000000001");
  EXPECT_EQ(fixed_seconds_text(kMin, 3), "-9223372036.855");
  EXPECT_EQ(fixed_seconds_text(kMax, 9), "9223372036.854775807");
}

TEST(TimeText, PrintAndParseRoundTripEveryNanosecond) {
  std::vector<std::int64_t> values = {0, 1, -1, 999'999'999, 1'000'000'000, -1'000'000'001, kMax, kMin, kMax - 1,
                                      kMin + 1, 1'700'000'000'123'456'789, -1'699'999'999'999'999'900};
  std::mt19937_64 rng(11);
  for (int i = 0; i < 10000; ++i) {
    values.push_back(static_cast<std::int64_t>(rng()));
    // Epoch times to the ns, and on a coarse grid (trailing zeros).
    const auto epoch = static_cast<std::int64_t>(1'700'000'000'000'000'000 + rng() % 1'000'000'000'000'000'000);
    values.push_back(epoch);
    values.push_back(epoch / 10'000'000 * 10'000'000);
  }
  for (const std::int64_t v : values) {
    const std::string text = exact_seconds_text(v);
    const ParsedTime back = parse_time_ns(text);
    ASSERT_EQ(back.status, TimeTextStatus::kExact) << text;
    ASSERT_EQ(back.ns, v) << text;
  }
}

TEST(TimeText, DurationsRoundToTheNanosecond) {
  EXPECT_EQ(round_to_ns(0.01), 10'000'000);
  EXPECT_EQ(round_to_ns(0.0003), 300'000);  // 0.3 ms, not quite 0.0003 as a double
  EXPECT_EQ(round_to_ns(60.0), 60'000'000'000);
  EXPECT_EQ(round_to_ns(1e300), kMax);
  EXPECT_EQ(round_to_ns(-1e300), kMin);
}

}  // namespace
}  // namespace sg::io
