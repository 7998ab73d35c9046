// sg-bridge-tcp as a user runs it: a small pose server in the test (the
// protocol of docs/BRIDGE.md on a loopback socket, ephemeral port) feeds the
// real binary, which publishes to a real sgd / sg record over Cyclone DDS on
// the loopback config. Every test uses cells of its own (name + pid).

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "sg/io/pose_log.hpp"
#include "sg/io/time_text.hpp"
#include "process.hpp"
#include "thesis_states.hpp"

namespace sg::test {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

const std::string kConfigDir = SG_SOURCE_CONFIG_DIR;
const std::string kLoopback = kConfigDir + "/dds/loopback.xml";
const std::string kThesisCell = kConfigDir + "/thesis_cell.toml";
const std::string kPyrepDir = std::string(SG_SOURCE_DIR) + "/sources/pyrep";
const std::string kThesisMap = kPyrepDir + "/thesis_cell_map.toml";

std::string unique_cell(const std::string& name) { return "bridge_" + name + "_" + std::to_string(getpid()); }
bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }
std::string dds_flags(const std::string& cell) { return " --cell " + cell + " --dds-config " + shell_quoted(kLoopback); }

// A pose server: listens on 127.0.0.1 (ephemeral port unless given), one
// client at a time.
class TestServer {
 public:
  explicit TestServer(std::uint16_t port = 0) {
    listener_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    setsockopt(listener_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(listener_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 || ::listen(listener_, 4) != 0) {
      ADD_FAILURE() << "cannot listen on 127.0.0.1:" << port;
    }
    socklen_t len = sizeof(a);
    getsockname(listener_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~TestServer() {
    close_client();
    if (listener_ >= 0) ::close(listener_);
  }
  TestServer(const TestServer&) = delete;
  TestServer& operator=(const TestServer&) = delete;

  [[nodiscard]] std::uint16_t port() const { return port_; }
  [[nodiscard]] std::string address() const { return "127.0.0.1:" + std::to_string(port_); }

  // Waits for the bridge to connect.
  bool accept(std::chrono::milliseconds timeout) {
    close_client();
    pollfd p{listener_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return false;
    client_ = ::accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC);
    return client_ >= 0;
  }
  bool send(std::string_view bytes) {
    while (!bytes.empty()) {
      const ssize_t n = ::send(client_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
      if (n <= 0) return false;
      bytes.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
  }
  void close_client() {
    if (client_ >= 0) ::close(client_);
    client_ = -1;
  }

 private:
  int listener_ = -1;
  int client_ = -1;
  std::uint16_t port_ = 0;
};

// A port on which nothing listens (bound, then let go).
std::uint16_t free_port() {
  TestServer probe;
  return probe.port();
}

std::string newline_frame(const std::string& payload) { return payload + "\n"; }
std::string length_frame(const std::string& payload) {
  const auto n = static_cast<std::uint32_t>(payload.size());
  std::string out = {static_cast<char>(n >> 24), static_cast<char>((n >> 16) & 0xff),
                     static_cast<char>((n >> 8) & 0xff), static_cast<char>(n & 0xff)};
  return out + payload;
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// CoppeliaSim's alpha, beta, gamma of a quaternion [x, y, z, w]:
// R = Rx(alpha) Ry(beta) Rz(gamma), so R02 = sin(beta),
// R12 = -sin(alpha) cos(beta), R22 = cos(alpha) cos(beta),
// R01 = -cos(beta) sin(gamma), R00 = cos(beta) cos(gamma).
std::array<double, 3> coppeliasim_angles(const std::array<double, 4>& q) {
  const Eigen::Matrix3d r = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  return {std::atan2(-r(1, 2), r(2, 2)), std::asin(std::clamp(r(0, 2), -1.0, 1.0)), std::atan2(-r(0, 1), r(0, 0))};
}

// The pose log of a scenario as the PyRep script would send it with
// thesis_cell_map.toml: t, then per object x y z alpha beta gamma, and the
// gripper's open amount (0.6 closed on a part, 1 open) after its pose.
std::vector<std::string> thesis_payloads(const std::string& scenario, const TempDir& dir) {
  const std::filesystem::path log = dir / "poses.jsonl";
  const ProcessResult sim = run(bin("sg-sim") + " --scenario " + shell_quoted(scenario_path(scenario)) + " --out " +
                                shell_quoted(log));
  EXPECT_EQ(sim.exit_code, 0) << sim.err;
  std::vector<io::LogIssue> issues;
  const Expected<std::vector<io::LogFrame>> frames = io::read_pose_log(log, issues);
  EXPECT_TRUE(frames.has_value() && issues.empty());
  const char* order[] = {"gripper_1", "cube_1", "cube_2", "cone_1"};
  std::map<std::string, io::LogObject> last;
  std::vector<std::string> out;
  for (const io::LogFrame& f : frames.value()) {
    for (const io::LogObject& o : f.objects) last[o.id] = o;
    std::string p = io::exact_seconds_text(f.t_ns);
    for (const char* id : order) {
      EXPECT_TRUE(last.count(id)) << id << " missing at t=" << io::exact_seconds_text(f.t_ns);
      const io::LogObject& o = last[id];
      const auto a = coppeliasim_angles(o.q);
      for (double v : {o.p[0], o.p[1], o.p[2], a[0], a[1], a[2]}) p += "," + num(v);
      if (std::string(id) == "gripper_1") p += o.closed == 1 ? ",0.6" : ",1.0";
    }
    out.push_back(p);
  }
  return out;
}

std::string bridge_command(const std::string& address, const std::string& map, const std::string& cell,
                           const std::string& extra) {
  return bin("sg-bridge-tcp") + " --connect " + address + " --map " + shell_quoted(map) + dds_flags(cell) + " " + extra;
}

void expect_thesis_through_bridge(const std::string& framing) {
  TempDir dir;
  const std::vector<std::string> payloads = thesis_payloads("thesis_test1_stacking.toml", dir);
  ASSERT_GT(payloads.size(), 2000u);
  const std::string cell = unique_cell("thesis_" + framing);
  Background sgd(bin("sgd") + dds_flags(cell));
  Background echo(bin("sg") + " echo --format json --timeout 3" + dds_flags(cell));
  ASSERT_TRUE(eventually([&] { return !echo.out().empty(); }, 15s)) << "no snapshot from sgd: " << echo.err();

  TestServer server;
  Background bridge(bridge_command(server.address(), kThesisMap, cell,
                                   "--config " + shell_quoted(kThesisCell) + " --framing " + framing));
  ASSERT_TRUE(server.accept(20s)) << bridge.err();
  // At 5 times the scenario's pace, on absolute deadlines (as test_service
  // publishes it with sg-sim --speed 5).
  const auto start = Clock::now();
  for (std::size_t k = 0; k < payloads.size(); ++k) {
    std::this_thread::sleep_until(start + std::chrono::microseconds(k * 2000));
    ASSERT_TRUE(server.send(framing == "length" ? length_frame(payloads[k]) : newline_frame(payloads[k])));
  }
  ASSERT_TRUE(echo.wait_exit(30s).has_value()) << "sg echo did not go quiet";
  expect_passes_through(graphs_of_records(echo.out()), kTest1);
  bridge.signal(SIGINT);
  ASSERT_EQ(bridge.wait_exit(5s), 0) << bridge.err();
  const std::string n = std::to_string(payloads.size());
  EXPECT_TRUE(contains(bridge.err(), "frames in " + n + ", published " + n + ", skipped 0")) << bridge.err();
  sgd.signal(SIGTERM);
  EXPECT_EQ(sgd.wait_exit(3s), 0) << sgd.err();
  EXPECT_FALSE(contains(sgd.err(), "refused")) << sgd.err();
}

TEST(BridgeTcp, ThesisStackingThroughTheBridgeNewlineFraming) { expect_thesis_through_bridge("newline"); }
TEST(BridgeTcp, ThesisStackingThroughTheBridgeLengthFraming) { expect_thesis_through_bridge("length"); }

// A small map: time, a gripper (closed flag), a cube: 1 + 7 + 6 = 14 numbers.
std::filesystem::path small_map(const TempDir& dir) {
  const std::filesystem::path map = dir / "small_map.toml";
  std::ofstream(map) << "[stream]\neuler = \"rpy\"\ntime = \"s\"\nlength_unit = \"mm\"\nangle_unit = \"deg\"\n"
                        "[[object]]\nid = \"gripper_1\"\ntype = \"gripper\"\n"
                        "[[object]]\nid = \"cube_1\"\ntype = \"cube\"\n";
  return map;
}
// A good frame of the small map at time t: the cube at x = 100 + t mm.
std::string small_frame(double t, int closed = 0) {
  return num(t) + ", 0,0,300, 0,0,0, " + std::to_string(closed) + ", " + num(100 + t) + ",0,25, 0,0,90";
}

std::unique_ptr<Background> start_recorder(const std::filesystem::path& log, const std::string& cell) {
  auto recorder = std::make_unique<Background>(bin("sg") + " record --timeout 3 --out " + shell_quoted(log) + dds_flags(cell));
  EXPECT_TRUE(eventually([&] { return contains(recorder->err(), "sg record: recording cell"); }, 15s))
      << recorder->err();
  return recorder;
}

std::vector<io::LogFrame> read_log(const std::filesystem::path& file) {
  std::vector<io::LogIssue> issues;
  Expected<std::vector<io::LogFrame>> frames = io::read_pose_log(file, issues);
  EXPECT_TRUE(frames.has_value());
  return frames ? std::move(frames.value()) : std::vector<io::LogFrame>{};
}

void expect_good_small_frames(const std::vector<io::LogFrame>& frames, const std::vector<double>& times) {
  ASSERT_EQ(frames.size(), times.size());
  for (std::size_t i = 0; i < times.size(); ++i) {
    EXPECT_EQ(frames[i].t_ns, std::llround(times[i] * 1e9));
    ASSERT_EQ(frames[i].objects.size(), 2u);
    EXPECT_EQ(frames[i].objects[0].id, "gripper_1");
    EXPECT_NEAR(frames[i].objects[0].p[2], 0.3, 1e-9);
    EXPECT_EQ(frames[i].objects[1].id, "cube_1");
    EXPECT_NEAR(frames[i].objects[1].p[0], (100 + times[i]) / 1000, 1e-9);
    EXPECT_NEAR(frames[i].objects[1].q[2], std::sqrt(0.5), 1e-6);  // 90 deg about z
  }
}

TEST(BridgeTcp, BadOversizedAndTruncatedNewlineFramesAreReportedAndSkipped) {
  TempDir dir;
  const std::string cell = unique_cell("bad_newline");
  const auto recorder = start_recorder(dir / "rec.jsonl", cell);
  TestServer server;
  Background bridge(bridge_command(server.address(), small_map(dir).string(), cell,
                                   "--max-frame-bytes 200 --retry-initial 5"));
  ASSERT_TRUE(server.accept(20s)) << bridge.err();
  std::string stream;
  stream += newline_frame(small_frame(0));                                       // 1 good
  stream += newline_frame("1, 0,0,300, 0,0,0, 0, 100,0,25, 0,0");                // 2 wrong count
  stream += newline_frame("2, 0,0,300, 0,0,0, 0, 100,zero,25, 0,0,90");          // 3 not a number
  stream += newline_frame("3, 0,0,300, 0,0,0, 0, 100,0,NaN, 0,0,90");            // 4 NaN
  stream += newline_frame("4, 0,0,300, 0,0,0, 2, 100,0,25, 0,0,90");             // 5 gripper 2
  stream += newline_frame(std::string(300, '7'));                                // 6 oversized
  stream += newline_frame(small_frame(0.5, 1));                                  // 7 good
  stream += small_frame(0.75).substr(0, 12);                                     // 8 truncated
  ASSERT_TRUE(server.send(stream));
  std::this_thread::sleep_for(200ms);  // let the bytes arrive before the close
  server.close_client();
  ASSERT_TRUE(eventually([&] { return contains(bridge.err(), "retrying in 5.000 s"); }, 15s)) << bridge.err();
  ASSERT_EQ(recorder->wait_exit(30s), 0) << recorder->err();
  const std::string err = bridge.err();
  EXPECT_TRUE(contains(err, "frame 2: skipped: 13 numbers; the map wants 14")) << err;
  EXPECT_TRUE(contains(err, "frame 3: skipped: number 10 of 14 (cube_1 y): not a number: 'zero'")) << err;
  EXPECT_TRUE(contains(err, "frame 4: skipped: number 11 of 14 (cube_1 z): not a finite number: 'NaN'")) << err;
  EXPECT_TRUE(contains(err, "frame 5: skipped: number 8 of 14 (gripper_1 gripper state): '2' is not 0 (open) or 1 (closed)"))
      << err;
  EXPECT_TRUE(contains(err, "frame 6: skipped: oversized: more than 200 bytes without a newline")) << err;
  EXPECT_TRUE(contains(err, "frame 8: skipped: truncated: the connection ended (closed by the server) after 12 bytes"))
      << err;
  EXPECT_TRUE(contains(err, "disconnected from " + server.address() + ": closed by the server; retrying in 5.000 s"))
      << err;
  expect_good_small_frames(read_log(dir / "rec.jsonl"), {0, 0.5});
  const auto stop = Clock::now();
  bridge.signal(SIGTERM);
  ASSERT_EQ(bridge.wait_exit(3s), 0) << bridge.err();
  EXPECT_LT(Clock::now() - stop, 1500ms) << "a stop while waiting to reconnect";
  EXPECT_TRUE(contains(bridge.err(),
                       "stopped by signal: frames in 8, published 2, skipped 6 (wrong count 1, not a number 1, "
                       "non-finite 1, bad gripper value 1, oversized 1, truncated 1), reconnects 0"))
      << bridge.err();
}

TEST(BridgeTcp, OversizedAndTruncatedLengthPrefixedFramesAreSkipped) {
  TempDir dir;
  const std::string cell = unique_cell("bad_length");
  const auto recorder = start_recorder(dir / "rec.jsonl", cell);
  TestServer server;
  Background bridge(bridge_command(server.address(), small_map(dir).string(), cell,
                                   "--framing length --max-frame-bytes 200 --retry-initial 5"));
  ASSERT_TRUE(server.accept(20s)) << bridge.err();
  std::string stream = length_frame(small_frame(0));            // 1 good
  stream += length_frame(std::string(1000, ' '));               // 2 oversized, skipped unread
  stream += length_frame("");                                   //   a heartbeat: no frame
  stream += length_frame(small_frame(1));                       // 3 good
  stream += length_frame("1 2 3 4 5 6 7 8 9 10 11 12 13 14 15");  // 4 wrong count
  stream += length_frame(small_frame(2)).substr(0, 14);         // 5 truncated: 4 + 10 bytes
  ASSERT_TRUE(server.send(stream));
  std::this_thread::sleep_for(200ms);
  server.close_client();
  ASSERT_TRUE(eventually([&] { return contains(bridge.err(), "retrying in"); }, 15s)) << bridge.err();
  ASSERT_EQ(recorder->wait_exit(30s), 0) << recorder->err();
  const std::string err = bridge.err();
  EXPECT_TRUE(contains(err, "frame 2: skipped: oversized: the length prefix says 1000 bytes, more than the maximum 200"))
      << err;
  EXPECT_TRUE(contains(err, "frame 4: skipped: 15 numbers; the map wants 14")) << err;
  const std::string whole = std::to_string(4 + small_frame(2).size());
  EXPECT_TRUE(contains(err, "frame 5: skipped: truncated: the connection ended (closed by the server) after 14 bytes "
                            "of it (of " + whole + " with the prefix)"))
      << err;
  expect_good_small_frames(read_log(dir / "rec.jsonl"), {0, 1});
  bridge.signal(SIGINT);
  ASSERT_EQ(bridge.wait_exit(3s), 0) << bridge.err();
}

// The waits the bridge announced, in order.
std::vector<std::string> announced_waits(const std::string& err) {
  std::vector<std::string> out;
  const std::regex re("retrying in ([0-9.]+) s");
  for (auto it = std::sregex_iterator(err.begin(), err.end(), re); it != std::sregex_iterator(); ++it) {
    out.push_back((*it)[1]);
  }
  return out;
}

TEST(BridgeTcp, AClosedConnectionIsRetriedWithBackOffAndFramesFlowAgain) {
  TempDir dir;
  const std::string cell = unique_cell("reconnect");
  const auto recorder = start_recorder(dir / "rec.jsonl", cell);
  TestServer server;
  Background bridge(bridge_command(server.address(), small_map(dir).string(), cell,
                                   "--retry-initial 0.2 --retry-max 0.8 --status-interval 0.5"));
  ASSERT_TRUE(server.accept(20s)) << bridge.err();
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(server.send(newline_frame(small_frame(k))));
  ASSERT_TRUE(eventually([&] { return contains(bridge.err(), "published 5"); }, 15s)) << bridge.err();
  server.close_client();
  // Three connections that deliver nothing: the wait doubles up to the maximum.
  std::vector<Clock::time_point> accepted;
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(server.accept(20s)) << bridge.err();
    accepted.push_back(Clock::now());
    if (k < 3) server.close_client();
  }
  for (int k = 5; k < 10; ++k) ASSERT_TRUE(server.send(newline_frame(small_frame(k))));
  ASSERT_TRUE(eventually([&] { return contains(bridge.err(), "published 10"); }, 15s)) << bridge.err();
  EXPECT_GE(accepted[2] - accepted[1], 750ms) << "the third wait is 0.8 s";
  EXPECT_GE(accepted[3] - accepted[2], 750ms);
  ASSERT_EQ(recorder->wait_exit(30s), 0) << recorder->err();
  expect_good_small_frames(read_log(dir / "rec.jsonl"), {0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
  bridge.signal(SIGINT);
  ASSERT_EQ(bridge.wait_exit(3s), 0) << bridge.err();
  const std::string err = bridge.err();
  EXPECT_EQ(announced_waits(err), (std::vector<std::string>{"0.200", "0.400", "0.800", "0.800"})) << err;
  EXPECT_TRUE(contains(err, "disconnected from " + server.address() + ": closed by the server; retrying in 0.200 s"))
      << err;
  EXPECT_TRUE(contains(err, "connected to " + server.address() + " (reconnect 4)")) << err;
  EXPECT_TRUE(contains(err, "status: connected, frames in 10, published 10")) << err;
  EXPECT_TRUE(contains(err, "stopped by signal: frames in 10, published 10, skipped 0, reconnects 4")) << err;
}

TEST(BridgeTcp, ARefusedConnectionAtStartIsRetriedUntilTheServerComes) {
  TempDir dir;
  const std::uint16_t port = free_port();
  const std::string address = "127.0.0.1:" + std::to_string(port);
  Background bridge(bridge_command(address, small_map(dir).string(), unique_cell("refused"),
                                   "--reader-wait 0 --retry-initial 0.1 --retry-max 0.4 --status-interval 0.3"));
  ASSERT_TRUE(eventually([&] { return contains(bridge.err(), "connection refused; retrying in 0.400 s"); }, 15s))
      << bridge.err();
  EXPECT_TRUE(contains(bridge.err(), "cannot connect to " + address + ": connection refused; retrying in 0.100 s"))
      << bridge.err();
  EXPECT_TRUE(eventually([&] { return contains(bridge.err(), "status: retrying, frames in 0"); }, 10s)) << bridge.err();
  TestServer server(port);
  ASSERT_TRUE(server.accept(20s)) << bridge.err();
  ASSERT_TRUE(server.send(newline_frame(small_frame(0))));
  ASSERT_TRUE(eventually([&] { return contains(bridge.err(), "published 1"); }, 15s)) << bridge.err();
  EXPECT_TRUE(contains(bridge.err(), "connected to " + address)) << bridge.err();
  bridge.signal(SIGTERM);
  ASSERT_EQ(bridge.wait_exit(3s), 0) << bridge.err();
  EXPECT_TRUE(contains(bridge.err(), "reconnects 0, failed connects ")) << bridge.err();
}

TEST(BridgeTcp, AStopWhileWaitingToReconnectEndsItWithinASecond) {
  TempDir dir;
  Background bridge(bridge_command("127.0.0.1:" + std::to_string(free_port()), small_map(dir).string(),
                                   unique_cell("stop"), "--reader-wait 0 --retry-initial 60 --retry-max 60"));
  ASSERT_TRUE(eventually([&] { return contains(bridge.err(), "retrying in 60.000 s"); }, 15s)) << bridge.err();
  const auto start = Clock::now();
  bridge.signal(SIGINT);
  ASSERT_EQ(bridge.wait_exit(3s), 0) << bridge.err();
  EXPECT_LT(Clock::now() - start, 1s) << bridge.err();
  EXPECT_TRUE(contains(bridge.err(), "stopped by signal")) << bridge.err();
}

TEST(BridgeTcp, BadCommandLinesAndMapsExitTwo) {
  TempDir dir;
  const std::string map = small_map(dir).string();
  const std::string b = bin("sg-bridge-tcp");
  const ProcessResult help = run(b + " --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* option : {"--connect", "--map", "--framing", "--max-frame-bytes", "--timeout", "--retry-initial",
                             "--retry-max", "--jitter", "--status-interval", "--config", "--cell", "--dds-config",
                             "--reader-wait"}) {
    EXPECT_TRUE(contains(help.out, option)) << option << " not in:\n" << help.out;
  }
  ProcessResult r = run(b + " --map " + shell_quoted(map));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--connect is required")) << r.err;
  r = run(b + " --connect 127.0.0.1:5005");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--map is required")) << r.err;
  r = run(b + " --connect 127.0.0.1:5005 --map");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "sg-bridge-tcp: --map needs a value")) << r.err;
  for (const char* bad : {"--max-frame-bytes 15", "--max-frame-bytes 1.5", "--timeout -1", "--timeout 86401",
                          "--retry-initial 0.0001", "--retry-max 0", "--jitter 1", "--status-interval x",
                          "--reader-wait nan"}) {
    r = run(b + " --connect 127.0.0.1:5005 --map " + shell_quoted(map) + " " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    const std::string option = std::string(bad).substr(0, std::string(bad).find(' '));
    EXPECT_TRUE(contains(r.err, "sg-bridge-tcp: " + option + ": must be")) << bad << "\n" << r.err;
  }
  r = run(b + " --connect 127.0.0.1:5005 --map " + shell_quoted(map) + " --retry-initial 2 --retry-max 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--retry-max (1.000 s) is below --retry-initial (2.000 s)")) << r.err;
  r = run(b + " --connect localhost --map " + shell_quoted(map));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "expected HOST:PORT")) << r.err;
  r = run(b + " --connect 127.0.0.1:70000 --map " + shell_quoted(map));
  EXPECT_EQ(r.exit_code, 2);
  r = run(b + " --conect 127.0.0.1:5005 --map " + shell_quoted(map));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "did you mean '--connect'")) << r.err;
  r = run(b + " --connect 127.0.0.1:5005 --map " + shell_quoted(map) + " --framing lenght");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "did you mean 'length'")) << r.err;
  r = run(b + " --connect 127.0.0.1:5005 --map /nonexistent/map.toml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "/nonexistent/map.toml: cannot open the map")) << r.err;

  const std::filesystem::path bad = dir / "bad.toml";
  std::ofstream(bad) << "[stream]\nangle_units = \"deg\"\n[[object]]\nid = \"cube_1\"\ntype = \"cubee\"\n";
  r = run(b + " --connect 127.0.0.1:5005 --map " + shell_quoted(bad));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, bad.string() + ":2: stream.angle_units: unknown key (did you mean 'angle_unit'?)"))
      << r.err;
  // The type is checked only against a cell.
  EXPECT_FALSE(contains(r.err, "cubee")) << r.err;
  r = run(b + " --connect 127.0.0.1:5005 --config " + shell_quoted(kThesisCell) + " --map " + shell_quoted(bad));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, bad.string() + ":5: object 'cube_1': unknown type 'cubee' (did you mean 'cube'?)"))
      << r.err;
  // The shipped map is good for the thesis cell.
  r = run_with_timeout(b + " --connect 127.0.0.1:1 --map " + shell_quoted(kThesisMap) + " --config " +
                           shell_quoted(kThesisCell) + " --reader-wait 0 --dds-config /nonexistent.xml",
                       10s);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--dds-config: /nonexistent.xml: no such file")) << r.err;
}

TEST(BridgeTcp, ThePyRepServerScriptCompiles) {
  if (std::system("command -v python3 >/dev/null 2>&1") != 0) GTEST_SKIP() << "python3 is not installed";
  TempDir dir;
  const ProcessResult r = run("PYTHONPYCACHEPREFIX=" + shell_quoted(dir.path()) + " python3 -m py_compile " +
                              shell_quoted(kPyrepDir + "/sg_pyrep_server.py"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const ProcessResult help = run("python3 " + shell_quoted(kPyrepDir + "/sg_pyrep_server.py") + " --help");
  EXPECT_EQ(help.exit_code, 0) << help.err;
  EXPECT_TRUE(contains(help.out, "--framing")) << help.out;
}

}  // namespace
}  // namespace sg::test
