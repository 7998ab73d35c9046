// The TCP bridge's socket-free half: Euler conventions, the map loader, the
// de-framer (both framings) and the frame parser.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "sg/bridge/euler.hpp"
#include "sg/bridge/frame.hpp"
#include "sg/bridge/map.hpp"
#include "sg/cell_config.hpp"
#include "sg/sim/scenario.hpp"

namespace sg::bridge {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

Eigen::Quaterniond eigen(const std::array<double, 4>& q) { return {q[3], q[0], q[1], q[2]}; }

Eigen::Vector3d rotate(const EulerConvention& c, double ax, double ay, double az, const Eigen::Vector3d& v) {
  return eigen(quaternion_from_euler(c, ax, ay, az)) * v;
}

void expect_near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const std::string& what) {
  EXPECT_LT((a - b).norm(), 1e-12) << what << ": got " << a.transpose() << ", expected " << b.transpose();
}

EulerConvention named(std::string_view name) {
  const std::optional<EulerConvention> c = euler_convention_named(name);
  EXPECT_TRUE(c.has_value()) << name;
  return c.value_or(EulerConvention{});
}

TEST(BridgeEuler, OneAngleIsARotationAboutItsAxisInEveryConvention) {
  for (const std::string_view name : euler_convention_names()) {
    const EulerConvention c = named(name);
    expect_near(rotate(c, 90 * kDeg, 0, 0, Eigen::Vector3d::UnitY()), Eigen::Vector3d::UnitZ(), std::string(name) + " x");
    expect_near(rotate(c, 0, 90 * kDeg, 0, Eigen::Vector3d::UnitZ()), Eigen::Vector3d::UnitX(), std::string(name) + " y");
    expect_near(rotate(c, 0, 0, 90 * kDeg, Eigen::Vector3d::UnitX()), Eigen::Vector3d::UnitY(), std::string(name) + " z");
  }
}

TEST(BridgeEuler, CoppeliaSimIsIntrinsicXyzAndRpyIsExtrinsicXyz) {
  // alpha = beta = 90 deg. CoppeliaSim: R = Rx(a) Ry(b) — the body turns
  // about its own x, then its own (new) y: body z ends on world x.
  const EulerConvention coppelia = named("coppeliasim");
  EXPECT_EQ(coppelia, named("intrinsic_xyz"));
  expect_near(rotate(coppelia, 90 * kDeg, 90 * kDeg, 0, Eigen::Vector3d::UnitZ()), Eigen::Vector3d::UnitX(),
              "coppeliasim");
  // RPY: R = Ry(b) Rx(a) — about world x, then world y: body z ends on world -y.
  const EulerConvention rpy = named("rpy");
  EXPECT_EQ(rpy, named("extrinsic_xyz"));
  expect_near(rotate(rpy, 90 * kDeg, 90 * kDeg, 0, Eigen::Vector3d::UnitZ()), -Eigen::Vector3d::UnitY(), "rpy");
}

TEST(BridgeEuler, EachConventionIsItsMatrixProduct) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (const std::string_view name : euler_convention_names()) {
    const EulerConvention c = named(name);
    for (int k = 0; k < 50; ++k) {
      const double a[3] = {angle(rng), angle(rng), angle(rng)};
      const Eigen::Vector3d axes[3] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
      Eigen::Matrix3d r[3];
      for (int i = 0; i < 3; ++i) {
        const auto axis = static_cast<std::size_t>(c.order[i]);
        r[i] = Eigen::AngleAxisd(a[axis], axes[axis]).toRotationMatrix();
      }
      const Eigen::Matrix3d expected = c.intrinsic ? Eigen::Matrix3d(r[0] * r[1] * r[2])
                                                   : Eigen::Matrix3d(r[2] * r[1] * r[0]);
      const Eigen::Quaterniond q = eigen(quaternion_from_euler(c, a[0], a[1], a[2]));
      EXPECT_NEAR(q.norm(), 1.0, 1e-12);
      EXPECT_LT((q.toRotationMatrix() - expected).norm(), 1e-12) << name;
    }
  }
}

TEST(BridgeEuler, ExtrinsicAbcIsIntrinsicCbaAndRpyMatchesTheScenarioPlayer) {
  const double a = 0.3, b = -1.1, c = 2.5;
  const char* orders[] = {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx"};
  for (const std::string o : orders) {
    const std::string reversed(o.rbegin(), o.rend());
    const Eigen::Quaterniond e = eigen(quaternion_from_euler(named("extrinsic_" + o), a, b, c));
    const Eigen::Quaterniond i = eigen(quaternion_from_euler(named("intrinsic_" + reversed), a, b, c));
    EXPECT_NEAR(std::abs(e.dot(i)), 1.0, 1e-12) << o;
  }
  const Eigen::Quaterniond sim = sim::quaternion_from_rpy_deg(a / kDeg, b / kDeg, c / kDeg);
  EXPECT_NEAR(std::abs(sim.dot(eigen(quaternion_from_euler(named("rpy"), a, b, c)))), 1.0, 1e-12);
  EXPECT_FALSE(euler_convention_named("zxz").has_value());
  EXPECT_FALSE(euler_convention_named("XYZ").has_value());
}

// ------------------------------------------------------------------ map

constexpr const char* kThesisMap = R"(
[stream]
euler = "coppeliasim"
length_unit = "m"
angle_unit = "rad"

[[object]]
id = "gripper_1"
type = "gripper"

[[object]]
id = "cube_1"
type = "cube"
)";

Map must_parse(const std::string& text, const CellConfig* cell = nullptr) {
  Expected<Map> m = parse_map(text, "map.toml", cell);
  EXPECT_TRUE(m.has_value()) << (m ? "" : m.error().message);
  return m ? std::move(m.value()) : Map{};
}

std::string parse_error(const std::string& text, const CellConfig* cell = nullptr) {
  Expected<Map> m = parse_map(text, "map.toml", cell);
  EXPECT_FALSE(m.has_value());
  return m ? "" : m.error().message;
}

TEST(BridgeMap, LaysOutTheFrameFromTheObjects) {
  const Map m = must_parse(kThesisMap);
  ASSERT_EQ(m.objects.size(), 2u);
  EXPECT_EQ(m.objects[0].gripper, GripperEncoding::kClosedFlag);  // a gripper sends a state by default
  EXPECT_EQ(m.objects[1].gripper, GripperEncoding::kNone);
  EXPECT_EQ(m.objects[0].first, 0u);
  EXPECT_EQ(m.objects[1].first, 7u);
  EXPECT_EQ(m.numbers, 13u);
  EXPECT_EQ(m.field_name(6), "gripper_1 gripper state");
  EXPECT_EQ(m.field_name(11), "cube_1 ry");
  const Map timed = must_parse(std::string("[stream]\ntime = \"ms\"\nlength_unit = \"mm\"\nangle_unit = \"deg\"\n") +
                               "[[object]]\nid = \"a\"\ntype = \"cube\"\n");
  EXPECT_EQ(timed.numbers, 7u);
  EXPECT_EQ(timed.objects[0].first, 1u);
  EXPECT_EQ(timed.field_name(0), "time");
  EXPECT_DOUBLE_EQ(timed.metres_per_unit, 0.001);
  EXPECT_DOUBLE_EQ(timed.radians_per_unit, kDeg);
}

TEST(BridgeMap, ErrorsNameTheLineAndSuggest) {
  std::string e = parse_error("[stream]\neuler = \"coppeliasin\"\n[[object]]\nid = \"a\"\ntype = \"cube\"\n");
  EXPECT_NE(e.find("map.toml:2: "), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'coppeliasim'"), std::string::npos) << e;
  e = parse_error("[[object]]\nid = \"a\"\ntyp = \"cube\"\n");
  EXPECT_NE(e.find("map.toml:3: object[0].typ: unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'type'"), std::string::npos) << e;
  EXPECT_NE(e.find("map.toml:1: object[0].type: missing: a type of the cell"), std::string::npos) << e;
  e = parse_error("[[object]]\nid = \"a\"\ntype = \"cube\"\n[[object]]\nid = \"a\"\ntype = \"cube\"\n");
  EXPECT_NE(e.find("map.toml:5: object 'a' is listed twice (first on line 1)"), std::string::npos) << e;
  e = parse_error("[[object]]\nid = \"g\"\ntype = \"gripper\"\ngripper_state = \"opening\"\n");
  EXPECT_NE(e.find("map.toml:1: object 'g': gripper_state = \"opening\" needs closed_below"), std::string::npos) << e;
  e = parse_error("[stream]\nmax_frame_bytes = 3\n[[object]]\nid = \"a\"\ntype = \"cube\"\n");
  EXPECT_NE(e.find("map.toml:2: stream.max_frame_bytes"), std::string::npos) << e;
  e = parse_error("[stream\n");
  EXPECT_NE(e.find("map.toml:1:8: TOML syntax error"), std::string::npos) << e;
  e = parse_error("[stream]\n");
  EXPECT_NE(e.find("lists no object"), std::string::npos) << e;
}

TEST(BridgeMap, WithACellTypesAreChecked) {
  Expected<CellConfig> cell = load_cell_config(std::string(SG_SOURCE_CONFIG_DIR) + "/thesis_cell.toml");
  ASSERT_TRUE(cell) << cell.error().message;
  must_parse(kThesisMap, &*cell);
  std::string e = parse_error("[[object]]\nid = \"c\"\ntype = \"cubr\"\n", &*cell);
  EXPECT_NE(e.find("map.toml:3: object 'c': unknown type 'cubr' (did you mean 'cube'?)"), std::string::npos) << e;
  e = parse_error("[[object]]\nid = \"c\"\ntype = \"cube\"\ngripper_state = \"closed_flag\"\n", &*cell);
  EXPECT_NE(e.find("map.toml:1: object 'c': type 'cube' is no gripper"), std::string::npos) << e;
  // Without a cell, an unknown type is left to sgd.
  must_parse("[[object]]\nid = \"c\"\ntype = \"cubr\"\n");
}

// ------------------------------------------------------------- deframer

std::string length_frame(std::string_view payload) {
  const auto n = static_cast<std::uint32_t>(payload.size());
  std::string out;
  out += static_cast<char>((n >> 24) & 0xff);
  out += static_cast<char>((n >> 16) & 0xff);
  out += static_cast<char>((n >> 8) & 0xff);
  out += static_cast<char>(n & 0xff);
  out += payload;
  return out;
}

struct Collected {
  std::vector<std::string> frames;
  std::vector<std::uint64_t> oversized;  // declared lengths
};

// Feeds `stream` in pieces of `chunk` bytes.
Collected feed(Deframer& sut, const std::string& stream, std::size_t chunk) {
  Collected c;
  for (std::size_t at = 0; at < stream.size(); at += chunk) {
    std::string_view bytes = std::string_view(stream).substr(at, chunk);
    while (!bytes.empty()) {
      const Deframer::Event e = sut.next(bytes);
      if (e.kind == Deframer::Event::Kind::kFrame) c.frames.emplace_back(e.payload);
      if (e.kind == Deframer::Event::Kind::kOversized) c.oversized.push_back(e.declared);
      if (e.kind == Deframer::Event::Kind::kNone) {
        EXPECT_TRUE(bytes.empty());
      }
    }
  }
  return c;
}

TEST(BridgeDeframer, NewlineFramesInAnyChunking) {
  const std::string stream = "1,2,3\n\n4 5 6\r\n" + std::string(40, 'x') + "\n7,8\n9";
  for (std::size_t chunk : {1u, 2u, 3u, 7u, 1000u}) {
    Deframer sut(Framing::kNewline, 16);
    const Collected c = feed(sut, stream, chunk);
    EXPECT_EQ(c.frames, (std::vector<std::string>{"1,2,3", "4 5 6", "7,8"})) << "chunk " << chunk;
    EXPECT_EQ(c.oversized, std::vector<std::uint64_t>{0}) << "chunk " << chunk;
    EXPECT_TRUE(sut.mid_frame()) << "'9' has no newline yet";
    EXPECT_EQ(sut.pending_bytes(), 1u);
    sut.reset();
    EXPECT_FALSE(sut.mid_frame());
  }
}

TEST(BridgeDeframer, NewlineLineOfExactlyTheMaximumIsTaken) {
  Deframer sut(Framing::kNewline, 8);
  const Collected c = feed(sut, "12345678\n123456789\nok\n", 1000);
  EXPECT_EQ(c.frames, (std::vector<std::string>{"12345678", "ok"}));
  EXPECT_EQ(c.oversized.size(), 1u);
  EXPECT_FALSE(sut.mid_frame());
}

TEST(BridgeDeframer, LengthPrefixedFramesInAnyChunking) {
  const std::string stream = length_frame("1,2,3") + length_frame("") + length_frame("4 5 6\n") + length_frame("7");
  for (std::size_t chunk : {1u, 2u, 3u, 5u, 1000u}) {
    Deframer sut(Framing::kLength, 16);
    const Collected c = feed(sut, stream, chunk);
    EXPECT_EQ(c.frames, (std::vector<std::string>{"1,2,3", "4 5 6\n", "7"})) << "chunk " << chunk;
    EXPECT_TRUE(c.oversized.empty());
    EXPECT_FALSE(sut.mid_frame());
  }
}

TEST(BridgeDeframer, AHugeLengthPrefixIsSkippedWithoutAllocatingIt) {
  Deframer sut(Framing::kLength, 16);
  // A prefix of 4 GiB - 1: reported at once, never buffered; the bytes
  // after it are skipped as its payload.
  std::string stream = "\xff\xff\xff\xff";
  stream += "abc";
  Collected c = feed(sut, stream, 1000);
  EXPECT_EQ(c.oversized, std::vector<std::uint64_t>{0xffffffffu});
  EXPECT_FALSE(sut.mid_frame()) << "an oversized frame was reported already";
  // An honest oversized frame is skipped and the next frame is read.
  Deframer honest(Framing::kLength, 16);
  c = feed(honest, length_frame(std::string(100, 'y')) + length_frame("1 2"), 7);
  EXPECT_EQ(c.oversized, std::vector<std::uint64_t>{100});
  EXPECT_EQ(c.frames, std::vector<std::string>{"1 2"});
}

TEST(BridgeDeframer, ATruncatedFrameSaysHowFarItGot) {
  Deframer sut(Framing::kLength, 64);
  const std::string whole = length_frame("1,2,3,4,5");
  feed(sut, whole.substr(0, 7), 1000);
  EXPECT_TRUE(sut.mid_frame());
  EXPECT_EQ(sut.pending_bytes(), 7u);
  EXPECT_EQ(sut.expected_bytes(), whole.size());
  sut.reset();
  feed(sut, whole.substr(0, 2), 1000);
  EXPECT_TRUE(sut.mid_frame()) << "half a prefix is a frame begun";
  EXPECT_EQ(sut.pending_bytes(), 2u);
}

// --------------------------------------------------------------- parser

class BridgeParse : public ::testing::Test {
 protected:
  void SetUp() override {
    map_ = must_parse(kThesisMap);
    prepare_frame(map_, frame_);
  }
  FrameError parse(std::string_view payload) { return parse_frame(payload, map_, frame_); }
  Map map_;
  BridgeFrame frame_;
};

TEST_F(BridgeParse, ReadsAGoodFrameInEverySeparatorStyle) {
  for (const char* text : {"0.1,0.2,0.3,0,0,0,1, 0.5,0.6,0.025,0,0,1.5707963267948966",
                           "0.1 0.2 0.3 0 0 0 1 0.5 0.6 0.025 0 0 1.5707963267948966",
                           "[0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 1.0, 0.5, 0.6, 0.025, 0.0, 0.0, 1.5707963267948966]",
                           "  +0.1,\t0.2 ,0.3,0,0,-0,1,5e-1,0.6,2.5e-2,0,0,1.5707963267948966 \r\n"}) {
    const FrameError e = parse(text);
    ASSERT_FALSE(e) << text << ": " << describe(e, map_, text);
    ASSERT_EQ(frame_.samples.size(), 2u);
    EXPECT_EQ(frame_.samples[0].id, "gripper_1");
    EXPECT_EQ(frame_.samples[0].closed, 1);
    EXPECT_DOUBLE_EQ(frame_.samples[0].position[0], 0.1);
    EXPECT_EQ(frame_.samples[1].type, "cube");
    EXPECT_EQ(frame_.samples[1].closed, -1);
    EXPECT_DOUBLE_EQ(frame_.samples[1].position[2], 0.025);
    // 90 degrees about z.
    EXPECT_NEAR(frame_.samples[1].orientation[2], std::sqrt(0.5), 1e-12);
    EXPECT_NEAR(frame_.samples[1].orientation[3], std::sqrt(0.5), 1e-12);
    EXPECT_EQ(validate_sample(frame_.samples[1]), SampleError::kOk);
  }
}

TEST_F(BridgeParse, ConvertsUnitsTimeAndGripperEncodings) {
  map_ = must_parse(R"(
[stream]
time = "ms"
length_unit = "mm"
angle_unit = "deg"
euler = "rpy"
[[object]]
id = "g"
type = "gripper"
gripper_state = "opening"
closed_below = 0.9
[[object]]
id = "h"
type = "gripper"
gripper_state = "open_flag"
)");
  prepare_frame(map_, frame_);
  ASSERT_FALSE(parse("1500, 100,200,25, 0,0,90, 0.95, 0,0,0, 90,0,0, 0"));
  EXPECT_TRUE(frame_.has_time);
  EXPECT_EQ(frame_.t_ns, 1'500'000'000);
  EXPECT_DOUBLE_EQ(frame_.samples[0].position[1], 0.2);
  EXPECT_NEAR(frame_.samples[0].orientation[2], std::sqrt(0.5), 1e-12);
  EXPECT_EQ(frame_.samples[0].closed, 0);  // 0.95 is not below 0.9: open
  EXPECT_EQ(frame_.samples[1].closed, 1);  // open_flag 0: closed
  EXPECT_NEAR(frame_.samples[1].orientation[0], std::sqrt(0.5), 1e-12);
  ASSERT_FALSE(parse("0, 0,0,0, 0,0,0, 0.6, 0,0,0, 0,0,0, 1"));
  EXPECT_EQ(frame_.samples[0].closed, 1);
  EXPECT_EQ(frame_.samples[1].closed, 0);
  FrameError e = parse("0, 0,0,0, 0,0,0, -0.1, 0,0,0, 0,0,0, 1");
  EXPECT_EQ(e.kind, FrameErrorKind::kBadGripperValue);
  EXPECT_EQ(e.field, 7u);
  e = parse("0, 0,0,0, 0,0,0, 0.1, 0,0,0, 0,0,0, 0.5");
  EXPECT_EQ(e.kind, FrameErrorKind::kBadGripperValue);
  EXPECT_EQ(describe(e, map_, "0, 0,0,0, 0,0,0, 0.1, 0,0,0, 0,0,0, 0.5"),
            "number 15 of 15 (h gripper state): '0.5' is not 1 (open) or 0 (closed)");
}

TEST_F(BridgeParse, EachMalformedFrameSaysWhatAndWhere) {
  struct Case {
    const char* payload;
    FrameErrorKind kind;
    std::uint32_t field;
    const char* message;
  };
  const Case cases[] = {
      {"0.1,0.2,0.3,0,0,0,1,0.5,0.6,0.025,0,0", FrameErrorKind::kTooFewNumbers, 0, "12 numbers; the map wants 13"},
      {"0.1,0.2,0.3,0,0,0,1,0.5,0.6,0.025,0,0,0,9", FrameErrorKind::kTooManyNumbers, 0, "14 numbers; the map wants 13"},
      {"0.1,0.2,0.3,0,0,0,1,0.5,0.6,abc,0,0,0", FrameErrorKind::kNotANumber, 9,
       "number 10 of 13 (cube_1 z): not a number: 'abc'"},
      {"0.1,0.2,0.3,0,nan,0,1,0.5,0.6,0.025,0,0,0", FrameErrorKind::kNonFinite, 4,
       "number 5 of 13 (gripper_1 ry): not a finite number: 'nan'"},
      {"0.1,0.2,0.3,0,0,0,1,0.5,0.6,0.025,0,0,inf", FrameErrorKind::kNonFinite, 12, "(cube_1 rz)"},
      {"0.1,0.2,0.3,0,0,0,1,0.5,0.6,0.025,0,0,1e999", FrameErrorKind::kNonFinite, 12, "'1e999'"},
      {"0.1,0.2,0.3,0,0,0,2,0.5,0.6,0.025,0,0,0", FrameErrorKind::kBadGripperValue, 6,
       "number 7 of 13 (gripper_1 gripper state): '2' is not 0 (open) or 1 (closed)"},
      {"0.1,0.2,,0.3,0,0,0,1,0.5,0.6,0.025,0,0", FrameErrorKind::kSyntax, 0, "at byte 9: an empty field"},
      {"[0.1,0.2,0.3,0,0,0,1,0.5,0.6,0.025,0,0,0", FrameErrorKind::kSyntax, 0, "a '[' without ']'"},
      {"0.1,0.2,0.3,0,0,0,1,0.5,0.6,0.025,0,0,0,", FrameErrorKind::kSyntax, 0, "a ',' at the end"},
      {"0x1,0.2,0.3,0,0,0,1,0.5,0.6,0.025,0,0,0", FrameErrorKind::kNotANumber, 0, "'0x1'"},
      {"--1,0.2,0.3,0,0,0,1,0.5,0.6,0.025,0,0,0", FrameErrorKind::kNotANumber, 0, "'--1'"},
      {"   ", FrameErrorKind::kEmpty, 0, "no numbers; expected 13"},
      {"0.1,abc,nan", FrameErrorKind::kTooFewNumbers, 0, "3 numbers; the map wants 13"},
  };
  for (const Case& c : cases) {
    const FrameError e = parse(c.payload);
    EXPECT_EQ(e.kind, c.kind) << c.payload;
    if (c.kind != FrameErrorKind::kTooFewNumbers && c.kind != FrameErrorKind::kTooManyNumbers &&
        c.kind != FrameErrorKind::kSyntax && c.kind != FrameErrorKind::kEmpty) {
      EXPECT_EQ(e.field, c.field) << c.payload;
    }
    const std::string m = describe(e, map_, c.payload);
    EXPECT_NE(m.find(c.message), std::string::npos) << c.payload << " -> " << m;
  }
  // A good frame after all of them still parses.
  EXPECT_FALSE(parse("0.1,0.2,0.3,0,0,0,0,0.5,0.6,0.025,0,0,0"));
  EXPECT_EQ(frame_.samples[0].closed, 0);
}

// A real cell stamps its frames with Unix epoch times, 1.7e9 s or 1.7e12 ms,
// where a double is 2.4e-7 s coarse: the time field goes from its text to
// integer nanoseconds without one.
TEST_F(BridgeParse, AnEpochTimeInSecondsOrMillisecondsIsExactToTheNanosecond) {
  const std::string one_cube = R"(
[[object]]
id = "cube_1"
type = "cube"
)";
  struct Case {
    const char* unit;
    const char* time;
    std::int64_t t_ns;
  };
  const Case cases[] = {
      {"s", "1700000000.123456789", 1'700'000'000'123'456'789},
      {"s", "+1700000000.000000001", 1'700'000'000'000'000'001},
      {"s", "1.7e9", 1'700'000'000'000'000'000},
      {"s", "-1699999999.9999999", -1'699'999'999'999'999'900},
      {"s", "1700000000.0000000015", 1'700'000'000'000'000'002},  // 10 decimals: the nearest ns
      {"ms", "1700000000123.456789", 1'700'000'000'123'456'789},
      {"ms", "1.700000000123456789e12", 1'700'000'000'123'456'789},
      {"ms", "1500", 1'500'000'000},
  };
  for (const Case& c : cases) {
    map_ = must_parse(std::string("[stream]\ntime = \"") + c.unit + "\"\n" + one_cube);
    prepare_frame(map_, frame_);
    const std::string payload = std::string(c.time) + ", 0.1,0.2,0.025, 0,0,0";
    const FrameError e = parse(payload);
    ASSERT_FALSE(e) << payload << ": " << describe(e, map_, payload);
    EXPECT_TRUE(frame_.has_time);
    EXPECT_EQ(frame_.t_ns, c.t_ns) << c.time << " " << c.unit;
  }
  // Beyond int64 nanoseconds (about 292 years): said, and the frame skipped.
  map_ = must_parse("[stream]\ntime = \"s\"\n" + one_cube);
  prepare_frame(map_, frame_);
  const std::string far = "1e300, 0.1,0.2,0.025, 0,0,0";
  const FrameError e = parse(far);
  EXPECT_EQ(e.kind, FrameErrorKind::kTimeOutOfRange);
  EXPECT_EQ(e.field, 0u);
  EXPECT_STREQ(reason_name(e.kind), "time out of range");
  EXPECT_NE(describe(e, map_, far).find("number 1 of 7 (time): '1e300' is out of range"), std::string::npos)
      << describe(e, map_, far);
}

}  // namespace
}  // namespace sg::bridge
