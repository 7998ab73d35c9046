// DDS Security end to end (docs/SECURITY.md): the files of
// scripts/make-dds-security (made once by the ctest fixture
// sg_security_make_files into SG_SECURITY_FILES), sgd with its identity, and
// pose sources with and without the right to publish rt/sg/<cell>/poses (the
// files grant the topics of every cell, rt/sg/*/poses: each test runs a cell
// of its own under the one CA). What Cyclone DDS 0.10.2 does with each is
// asserted, not assumed:
// - an unauthenticated participant (no Security section) is never matched:
//   sgd's reader takes none of its samples;
// - an authenticated identity without the permission cannot create the writer
//   (DDS_RETCODE_NOT_ALLOWED_BY_SECURITY), and the tools say so;
// - an identity that signs itself a permissions document is refused by sgd
//   when it validates that participant's permissions;
// - a participant whose own permissions document was altered does not start.

#include <sys/stat.h>
#include <unistd.h>

#include <map>
#include <optional>
#include <regex>

#include "sg/dds/dds_edge.hpp"
#include "thesis_states.hpp"

namespace sg::test {
namespace {

const std::filesystem::path kFiles = SG_SECURITY_FILES;
const std::string kLoopback = std::string(SG_SOURCE_CONFIG_DIR) + "/dds/loopback.xml";

std::filesystem::path config_of(const std::string& identity) { return kFiles / (identity + ".xml"); }

// A cell name of this test alone: tests running side by side never share one.
std::string cell_for(const std::string& test) { return "sec_" + test + "_" + std::to_string(getpid()); }

std::string sgd_command(const std::string& cell) {
  return bin("sgd") + " --cell " + cell + " --dds-config " + shell_quoted(config_of("sgd"));
}
std::string echo_command(const std::string& cell, double timeout_s) {
  return bin("sg") + " echo --format json --cell " + cell + " --timeout " + std::to_string(timeout_s) +
         " --dds-config " + shell_quoted(config_of("subscriber"));
}
std::string publish_command(const std::string& scenario, const std::string& cell, double speed,
                            const std::filesystem::path& dds_config) {
  return bin("sg-sim") + " --scenario " + shell_quoted(scenario_path(scenario)) + " --publish --cell " + cell +
         " --speed " + std::to_string(speed) + " --dds-config " + shell_quoted(dds_config);
}

// sgd of a cell, and `sg status` reading its status as the subscriber
// identity (so the status itself comes through authenticated DDS).
class SecuredCell {
 public:
  explicit SecuredCell(const std::string& test)
      : name_(cell_for(test)),
        sgd_(sgd_command(name_)),
        status_(bin("sg") + " status --format json --cell " + name_ + " --dds-config " +
                shell_quoted(config_of("subscriber"))) {}

  [[nodiscard]] const std::string& name() const { return name_; }
  Background& sgd() { return sgd_; }

  // Every complete status line so far.
  [[nodiscard]] std::vector<nlohmann::json> statuses() const {
    std::vector<nlohmann::json> all;
    const std::string out = status_.out();
    std::size_t begin = 0;
    for (std::size_t end = out.find('\n'); end != std::string::npos; end = out.find('\n', begin)) {
      all.push_back(nlohmann::json::parse(out.substr(begin, end - begin)));
      begin = end + 1;
    }
    return all;
  }
  [[nodiscard]] std::optional<nlohmann::json> last_status() const {
    auto all = statuses();
    if (all.empty()) return std::nullopt;
    return all.back();
  }
  // Waits for the first status: sgd runs and the subscriber is authenticated.
  void wait_until_serving() {
    ASSERT_TRUE(eventually([&] { return last_status().has_value(); }, std::chrono::seconds(20)))
        << "no status from sgd through the secured domain; sgd said:\n"
        << sgd_.err() << "\nsg status said:\n"
        << status_.err();
  }
  // A status sgd wrote after now (it writes one a second): what it counted
  // up to here.
  nlohmann::json next_status() {
    const double after = last_status() ? (*last_status())["stamp"].get<double>() : -1.0;
    std::optional<nlohmann::json> next;
    EXPECT_TRUE(eventually(
        [&] {
          next = last_status();
          return next && (*next)["stamp"].get<double>() > after;
        },
        std::chrono::seconds(10)))
        << "sgd's status stopped; sgd said:\n"
        << sgd_.err();
    return next.value_or(nlohmann::json::object());
  }
  // Nothing reached sgd's engine: no frame, no object, no bad sample.
  void expect_untouched() {
    const nlohmann::json s = next_status();
    EXPECT_EQ(s.value("frames_received", -1), 0) << s.dump();
    EXPECT_EQ(s.value("objects", -1), 0) << s.dump();
    EXPECT_EQ(s.value("input_errors", -1), 0) << s.dump();
    for (const auto& earlier : statuses()) EXPECT_EQ(earlier["frames_received"], 0) << earlier.dump();
  }
  void stop() {
    sgd_.signal(SIGTERM);
    EXPECT_EQ(sgd_.wait_exit(std::chrono::seconds(3)), 0) << sgd_.err();
  }

 private:
  std::string name_;
  Background sgd_;
  Background status_;
};

// Frames of the cell with an object of its own, `intruder_1`, from a source
// of its own name.
class Intruder {
 public:
  void write_for(dds_entity_t writer, std::chrono::milliseconds how_long) {
    const auto end = std::chrono::steady_clock::now() + how_long;
    while (std::chrono::steady_clock::now() < end) {
      const io::LogFrame frame{static_cast<std::int64_t>(sequence_) * 10'000'000,
                               {{"intruder_1", "cube", {0.3, 0.3, 0.025}, {0, 0, 0, 1}, -1}},
                               0};
      ASSERT_TRUE(msg_.fill("intruder", ++sequence_, frame));
      EXPECT_EQ(dds_write(writer, &msg_.sample()), DDS_RETCODE_OK);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

 private:
  std::uint64_t sequence_ = 0;
  dds::PoseArrayMessage msg_;
};

// The current graph of a cell, as the subscriber identity reads it.
std::string current_graph(const std::string& cell) {
  const ProcessResult r = run_with_timeout(echo_command(cell, 1.5), std::chrono::seconds(20));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.out;
}

TEST(DdsSecurity, ThePermittedSourceAndSubscriberGetTheGraph) {
  const std::string cell = cell_for("permitted");
  Background sgd(sgd_command(cell));
  Background echo(echo_command(cell, 4));
  ASSERT_TRUE(eventually([&] { return !echo.out().empty(); }, std::chrono::seconds(20)))
      << "no snapshot through the secured domain; sgd said:\n"
      << sgd.err() << "\nsg echo said:\n"
      << echo.err();
  const ProcessResult sim = run_with_timeout(
      publish_command("thesis_test1_stacking.toml", cell, 5, config_of("source")), std::chrono::seconds(40));
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  ASSERT_TRUE(echo.wait_exit(std::chrono::seconds(20)).has_value()) << "sg echo did not go quiet";
  expect_passes_through(graphs_of_records(echo.out()), kTest1);
  sgd.signal(SIGTERM);
  EXPECT_EQ(sgd.wait_exit(std::chrono::seconds(3)), 0) << sgd.err();
}

TEST(DdsSecurity, AnUnauthenticatedParticipantNeverReachesSgd) {
  SecuredCell cell("unauthenticated");
  cell.wait_until_serving();
  {
    // The plain loopback config: no Security section, as any process on the
    // network could run. Cyclone creates the writer (locally nothing is
    // checked); the secured sgd never matches it (its log at 'finest' says
    // "Non secure remote writer ... is not allowed").
    Expected<dds::Participant> plain = dds::Participant::create(std::filesystem::path(kLoopback), cell.name());
    ASSERT_TRUE(plain) << plain.error().message;
    const Expected<dds_entity_t> writer = plain->writer(dds::Topic::kPoses);
    ASSERT_TRUE(writer) << writer.error().message;
    Intruder().write_for(*writer, std::chrono::milliseconds(2500));
  }
  cell.expect_untouched();
  // sgd was listening all along: the permitted source's frames are counted,
  // and the graph holds the scenario's four objects, not the intruder.
  const ProcessResult sim = run_with_timeout(
      publish_command("thesis_test1_stacking.toml", cell.name(), 20, config_of("source")), std::chrono::seconds(40));
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  ASSERT_TRUE(eventually([&] { return cell.last_status()->value("objects", 0) == 4; }, std::chrono::seconds(10)))
      << cell.last_status()->dump();
  EXPECT_GT(cell.next_status().value("frames_received", 0), 0);
  const std::string graph = current_graph(cell.name());
  EXPECT_NE(graph.find("cone_1"), std::string::npos) << graph;
  EXPECT_EQ(graph.find("intruder_1"), std::string::npos) << graph;
  cell.stop();
}

TEST(DdsSecurity, AnAuthenticatedIdentityWithoutThePermissionCannotWritePoses) {
  SecuredCell cell("unpermitted");
  cell.wait_until_serving();
  // The tools: sg-sim stops before its first frame and says why.
  const ProcessResult sim = run_with_timeout(
      publish_command("thesis_test1_stacking.toml", cell.name(), 20, config_of("rogue")), std::chrono::seconds(30));
  EXPECT_NE(sim.exit_code, 0);
  EXPECT_NE(sim.err.find("cannot create a writer of rt/sg/" + cell.name() + "/poses: Not Allowed By Security"),
            std::string::npos)
      << sim.err;
  EXPECT_EQ(sim.err.find("published"), std::string::npos) << sim.err;
  {
    // The API: the identity is authenticated and may join (it reads sgd's
    // status, as its permissions allow), but Cyclone refuses it a writer of
    // the poses, and a reader of them too.
    Expected<dds::Participant> rogue = dds::Participant::create(config_of("rogue"), cell.name());
    ASSERT_TRUE(rogue) << rogue.error().message;
    const Expected<dds_entity_t> writer = rogue->writer(dds::Topic::kPoses);
    ASSERT_FALSE(writer);
    EXPECT_NE(writer.error().message.find("Not Allowed By Security"), std::string::npos) << writer.error().message;
    const Expected<dds_entity_t> reader = rogue->reader(dds::Topic::kPoses);
    ASSERT_FALSE(reader);
    EXPECT_NE(reader.error().message.find("Not Allowed By Security"), std::string::npos) << reader.error().message;
    const Expected<dds_entity_t> status = rogue->reader(dds::Topic::kStatus);
    ASSERT_TRUE(status) << status.error().message;
    bool seen = false;
    EXPECT_TRUE(eventually(
        [&] {
          dds::take_each<sg_msgs_msg_dds__Status_>(*status, [&](const sg_msgs_msg_dds__Status_&) { seen = true; });
          return seen;
        },
        std::chrono::seconds(15)))
        << "the rogue identity is authenticated and may read the status";
  }
  cell.expect_untouched();
  cell.stop();
}

TEST(DdsSecurity, SelfSignedPermissionsAreRefusedBySgd) {
  // The rogue identity (its certificate from the cell's CA) with a CA of its
  // own that signs it a permissions document granting rt/sg/*/poses, and the
  // governance again. Locally its writer is then created; sgd validates the
  // remote permissions against the cell's permissions CA and refuses the
  // participant.
  TempDir forged;
  const std::string ca = (forged / "ca.pem").string(), key = (forged / "ca.key").string();
  const std::string permissions = (forged / "permissions.p7s").string();
  const std::string governance = (forged / "governance.p7s").string();
  std::string grant = slurp(kFiles / "source" / "permissions.xml");
  grant = std::regex_replace(grant, std::regex("CN=source,"), "CN=rogue,");
  std::ofstream(forged / "permissions.xml") << grant;
  const ProcessResult made = run(
      "openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out " + key +
      " && openssl req -x509 -new -key " + key + " -days 30 -subj '/O=sg cell security_test/CN=forger' " +
      "-addext keyUsage=critical,digitalSignature,keyCertSign -out " + ca + " && openssl smime -sign -text -in " +
      (forged / "permissions.xml").string() + " -out " + permissions + " -signer " + ca + " -inkey " + key +
      " && openssl smime -sign -text -in " + (kFiles / "governance.xml").string() + " -out " + governance +
      " -signer " + ca + " -inkey " + key);
  ASSERT_EQ(made.exit_code, 0) << made.err;
  std::string config = slurp(config_of("rogue"));
  config = std::regex_replace(config, std::regex("<PermissionsCA>[^<]*"), "<PermissionsCA>file:" + ca);
  config = std::regex_replace(config, std::regex("<Governance>[^<]*"), "<Governance>file:" + governance);
  config = std::regex_replace(config, std::regex("<Permissions>[^<]*"), "<Permissions>file:" + permissions);
  std::ofstream(forged / "forged.xml") << config;

  SecuredCell cell("forged");
  cell.wait_until_serving();
  {
    Expected<dds::Participant> rogue = dds::Participant::create(forged / "forged.xml", cell.name());
    ASSERT_TRUE(rogue) << rogue.error().message;
    const Expected<dds_entity_t> writer = rogue->writer(dds::Topic::kPoses);
    ASSERT_TRUE(writer) << "its own (forged) permissions allow it locally: " << writer.error().message;
    EXPECT_FALSE(dds::wait_for_reader(*writer, std::chrono::milliseconds(2500)))
        << "no authenticated participant matches a writer whose permissions the cell's CA did not sign";
    Intruder().write_for(*writer, std::chrono::milliseconds(500));
  }
  cell.expect_untouched();
  cell.stop();
  const std::string log = cell.sgd().err();
  EXPECT_NE(log.find("Could not get remote participant"), std::string::npos) << log;
  EXPECT_NE(log.find("permissions from plugin"), std::string::npos) << log;
}

TEST(DdsSecurity, ATamperedPermissionsDocumentStopsTheParticipant) {
  // sgd's own permissions, one topic changed after signing: the signature no
  // longer verifies and Cyclone refuses to create the participant.
  TempDir dir;
  std::string signed_text = slurp(kFiles / "sgd" / "permissions.p7s");
  const std::string from = "<topic>rt/sg/*/scene_graph</topic>";
  std::string to = "<topic>rt/sg/*/poses</topic>";
  to.resize(from.size(), ' ');  // the same length: only the signature tells
  const std::size_t at = signed_text.find(from);
  ASSERT_NE(at, std::string::npos);
  signed_text.replace(at, from.size(), to);
  std::ofstream(dir / "permissions.p7s") << signed_text;
  std::string config = slurp(config_of("sgd"));
  config = std::regex_replace(config, std::regex("<Permissions>[^<]*"),
                              "<Permissions>file:" + (dir / "permissions.p7s").string());
  std::ofstream(dir / "sgd.xml") << config;

  const ProcessResult r = run_with_timeout(bin("sgd") + " --cell " + cell_for("tampered") + " --dds-config " +
                                               shell_quoted(dir / "sgd.xml"),
                                           std::chrono::seconds(20));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("Error occurred while validating local permissions"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("signature failure"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sgd: cannot create a DDS participant"), std::string::npos) << r.err;
}

mode_t mode_of(const std::filesystem::path& p) {
  struct stat st {};
  EXPECT_EQ(stat(p.c_str(), &st), 0) << p;
  return st.st_mode & 0777;
}

std::map<std::string, std::pair<std::string, std::filesystem::file_time_type>> snapshot(
    const std::filesystem::path& dir) {
  std::map<std::string, std::pair<std::string, std::filesystem::file_time_type>> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[e.path().string()] = {slurp(e.path()), e.last_write_time()};
  }
  return files;
}

TEST(DdsSecurity, TheScriptIsIdempotentAndKeepsKeysPrivate) {
  TempDir dir;
  const std::string make = std::string(SG_MAKE_DDS_SECURITY) + " " + shell_quoted(dir / "c") +
                           " --cell line_7 --grant-cells line_7 --identities sgd,robot_2:source --days 30";
  const ProcessResult first = run(make);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_EQ(mode_of(dir / "c" / "private"), 0700u);
  EXPECT_EQ(mode_of(dir / "c" / "private" / "ca.key"), 0600u);
  EXPECT_EQ(mode_of(dir / "c" / "sgd" / "identity.key"), 0600u);
  EXPECT_EQ(mode_of(dir / "c" / "robot_2" / "identity.key"), 0600u);
  EXPECT_EQ(mode_of(dir / "c" / "robot_2.xml"), 0644u);
  const std::string grant = slurp(dir / "c" / "robot_2" / "permissions.xml");
  EXPECT_NE(grant.find("<subject_name>CN=robot_2,O=sg cell line_7</subject_name>"), std::string::npos) << grant;
  EXPECT_NE(grant.find("<publish>\n          <topics>\n            <topic>rt/sg/line_7/poses</topic>"),
            std::string::npos)
      << grant;
  EXPECT_EQ(grant.find("rt/sg/*"), std::string::npos) << "--grant-cells names the cell alone: " << grant;
  const ProcessResult subject =
      run("openssl x509 -noout -subject -nameopt RFC2253 -in " + shell_quoted(dir / "c" / "robot_2" / "identity.pem"));
  EXPECT_EQ(subject.out, "subject=CN=robot_2,O=sg cell line_7\n");
  const std::string config = slurp(dir / "c" / "robot_2.xml");
  EXPECT_NE(config.find("<Permissions>file:" + (dir / "c" / "robot_2" / "permissions.p7s").string()), std::string::npos)
      << config;
  EXPECT_NE(config.find("libdds_security_crypto.so\""), std::string::npos) << config;

  const auto before = snapshot(dir / "c");
  const ProcessResult again = run(make);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(again.err.find("certificate for"), std::string::npos) << "no certificate made again: " << again.err;
  const auto after = snapshot(dir / "c");
  ASSERT_EQ(before.size(), after.size());
  for (const auto& [path, file] : before) {
    EXPECT_EQ(after.at(path).first, file.first) << path << " changed";
    EXPECT_EQ(after.at(path).second, file.second) << path << " was written again";
  }

  EXPECT_EQ(run(std::string(SG_MAKE_DDS_SECURITY) + " " + shell_quoted(dir / "d") + " --identities bob").exit_code, 2);
  const ProcessResult other_cell = run(std::string(SG_MAKE_DDS_SECURITY) + " " + shell_quoted(dir / "c") +
                                       " --cell line_8 --identities sgd");
  EXPECT_EQ(other_cell.exit_code, 2);
  EXPECT_NE(other_cell.err.find("not the one of cell 'line_8'"), std::string::npos) << other_cell.err;
}

}  // namespace
}  // namespace sg::test
