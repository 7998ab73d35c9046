// The command-line helpers every sg executable shares (io/include/sg/io/cli.hpp).

#include <gtest/gtest.h>

#include <new>
#include <stdexcept>

#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"

namespace sg::cli {
namespace {

int returns_seven(int, char**) { return 7; }
int throws_runtime_error(int, char**) { throw std::runtime_error("the disk is gone"); }
int throws_bad_alloc(int, char**) { throw std::bad_alloc(); }
int throws_an_int(int, char**) { throw 42; }

TEST(Cli, GuardedMainPassesTheBodysExitCodeThrough) {
  char name[] = "sg-test";
  char* argv[] = {name, nullptr};
  EXPECT_EQ(guarded_main("sg-test", returns_seven, 1, argv), 7);
}

TEST(Cli, AnEscapingExceptionEndsTheToolWithOneLineAndExitFailure) {
  char name[] = "sg-test";
  char* argv[] = {name, nullptr};
  testing::internal::CaptureStderr();
  EXPECT_EQ(guarded_main("sg-test", throws_runtime_error, 1, argv), kExitFailure);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "sg-test: stopped by an unexpected error: the disk is gone\n");
  testing::internal::CaptureStderr();
  EXPECT_EQ(guarded_main("sg-test", throws_bad_alloc, 1, argv), kExitFailure);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("sg-test: stopped by an unexpected error: std::bad_alloc"),
            std::string::npos);
  testing::internal::CaptureStderr();
  EXPECT_EQ(guarded_main("sg-test", throws_an_int, 1, argv), kExitFailure);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "sg-test: stopped by an unexpected error of unknown kind\n");
}

TEST(Cli, NumbersMustBeWholeAndFinite) {
  EXPECT_EQ(parse_number("0.25"), 0.25);
  EXPECT_EQ(parse_number("-3e2"), -300.0);
  for (const char* bad : {"", " ", "1.5x", "nan", "inf", "-Infinity", "1e999", "0x"}) {
    EXPECT_FALSE(parse_number(bad)) << bad;
  }
}

// --at: each time from its text, to the nanosecond, epoch times too (as a
// double, 1700000000.123456789 would be 1700000000.1234567).
TEST(Cli, TimesAreExactNanosecondsFromTheirText) {
  const auto list = parse_time_list("1,1700000000.123456789,-0.5,1.7e9");
  ASSERT_TRUE(list);
  EXPECT_EQ(*list, (std::vector<std::int64_t>{1'000'000'000, 1'700'000'000'123'456'789, -500'000'000,
                                              1'700'000'000'000'000'000}));
  EXPECT_EQ(parse_time("10", io::kMillisecondsDigits), 10'000'000);
  EXPECT_EQ(parse_time("0.0000000005"), 1) << "finer than 1 ns: rounded";
  for (const char* bad : {"", "1,,2", "1,nan", "1e300", "abc", "1, 2"}) {
    EXPECT_FALSE(parse_time_list(bad)) << bad;
  }
}

// A misspelt option ("--pose x" for "--poses x") also leaves a required
// option out: the misspelling is what CommandLine reports.
TEST(CommandLine, AMisspeltOptionIsReportedBeforeTheRequiredOneItLeavesOut) {
  std::string poses;
  CommandLine line("sg-test", "a test");
  line.app().add_option("--poses", poses, "the log")->required();
  const char* typo[] = {"sg-test", "--pose", "x.jsonl"};
  testing::internal::CaptureStderr();
  EXPECT_EQ(line.parse(3, typo), std::optional<int>(kExitBadInput));
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("sg-test: unknown option '--pose' (did you mean '--poses'?)"), std::string::npos) << err;

  CommandLine bare("sg-test", "a test");
  bare.app().add_option("--poses", poses, "the log")->required();
  const char* none[] = {"sg-test"};
  testing::internal::CaptureStderr();
  EXPECT_EQ(bare.parse(1, none), std::optional<int>(kExitBadInput));
  EXPECT_NE(testing::internal::GetCapturedStderr().find("sg-test: --poses is required"), std::string::npos);
}

}  // namespace
}  // namespace sg::cli
