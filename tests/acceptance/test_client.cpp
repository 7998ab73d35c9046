// sg::client (docs/CLIENT.md) against sgd on the thesis cell, in separate
// processes: the stacking example's loop, a bad condition, a wait that
// times out, a wait that comes true, and on_change's flips.

#include <unistd.h>

#include <regex>

#include "sg/client.hpp"
#include "thesis_states.hpp"

namespace sg::test {
namespace {

const std::string kDds = std::string(SG_SOURCE_CONFIG_DIR) + "/dds/loopback.xml";

std::string cell_for(const std::string& test) { return "cl_" + test + "_" + std::to_string(getpid()); }
std::string sgd_command(const std::string& cell) {
  return bin("sgd") + " --cell " + cell + " --dds-config " + shell_quoted(kDds);
}
std::string publish_command(const std::string& cell) {
  return bin("sg-sim") + " --scenario " + shell_quoted(scenario_path("thesis_test1_stacking.toml")) +
         " --publish --cell " + cell + " --speed 10 --dds-config " + shell_quoted(kDds);
}

TEST(Client, TheStackingExampleSeesEachPreHoldBeforeItsPost) {
  const std::string cell = cell_for("example");
  Background sgd(sgd_command(cell));
  Background example(std::string(SG_EXAMPLE_STACK) + " " + cell + " " + shell_quoted(kDds));
  // It is connected and has the event it starts from: the scene may start.
  ASSERT_TRUE(eventually([&] { return example.out().find(" at event ") != std::string::npos; }, std::chrono::seconds(15)))
      << example.err();
  ASSERT_EQ(run(publish_command(cell)).exit_code, 0);
  ASSERT_EQ(example.wait_exit(std::chrono::seconds(30)), 0) << example.out() << example.err();
  const std::string out = example.out();
  const std::regex line(R"((\w+\([^)]*\)): (pre|post) holds at event (\d+))");
  std::vector<std::tuple<std::string, std::string, std::uint64_t>> seen;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), line); it != std::sregex_iterator(); ++it) {
    seen.emplace_back((*it)[1], (*it)[2], std::stoull((*it)[3]));
  }
  const std::vector<std::string> ops = {"pick(cube_1)", "stack(cube_1, cube_2)", "pick(cone_1)", "stack(cone_1, cube_1)"};
  ASSERT_EQ(seen.size(), 2 * ops.size()) << out;
  for (std::size_t i = 0; i < ops.size(); ++i) {
    const auto& [pre_op, pre, pre_event] = seen[2 * i];
    const auto& [post_op, post, post_event] = seen[2 * i + 1];
    EXPECT_EQ(pre_op, ops[i]);
    EXPECT_EQ(pre, "pre");
    EXPECT_EQ(post_op, ops[i]);
    EXPECT_EQ(post, "post");
    // Each action's pre and post contradict each other: the pre held at an
    // earlier event; and the next pre no earlier than this post.
    EXPECT_LT(pre_event, post_event) << out;
    if (i > 0) {
      EXPECT_LE(std::get<2>(seen[2 * i - 1]), pre_event) << out;
    }
  }
  EXPECT_NE(out.find("tower: built"), std::string::npos) << out;
}

TEST(Client, ABadConditionATimeoutAWaitThatComesTrueAndOnChangesFlips) {
  const std::string cell = cell_for("api");
  Background sgd(sgd_command(cell));
  Client client(cell, std::filesystem::path(kDds));
  ASSERT_TRUE(client.wait_for_service(std::chrono::seconds(15)));
  EXPECT_EQ(client.cell(), cell);

  // A parse error: not understood, with the column and a caret.
  Answer a = client.check("on_top_of(cube_1 cube_2)");
  EXPECT_FALSE(a.understood);
  EXPECT_NE(a.error.find(":18: expected ',' or ')'"), std::string::npos) << a.error;
  EXPECT_NE(a.error.find("\n  on_top_of(cube_1 cube_2)\n                   ^"), std::string::npos) << a.error;
  a = client.wait_for("on_top_of(cube_1 cube_2)", std::chrono::seconds(10));
  EXPECT_FALSE(a.understood);
  EXPECT_NE(a.error.find("^"), std::string::npos) << a.error;
  a = client.check_action("stakc", {"cube_1"}, false);
  EXPECT_FALSE(a.understood);
  EXPECT_NE(a.error.find("no action 'stakc'"), std::string::npos) << a.error;

  // A wait that times out: the answer says why not.
  const auto start = std::chrono::steady_clock::now();
  a = client.wait_for("on_top_of(cube_2, cone_1)", std::chrono::milliseconds(500));
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(500));
  ASSERT_TRUE(a.understood) << a.error;
  EXPECT_FALSE(a.holds);
  EXPECT_EQ(a.missing, std::vector<std::string>{"on_top_of(cube_2, cone_1)"});
  EXPECT_NE(a.explanation.find("missing: on_top_of(cube_2, cone_1)"), std::string::npos) << a.explanation;

  // A watch sgd refuses throws, saying why.
  try {
    client.on_change("bad", "on_top_of(cone_1)", [](bool, std::uint64_t) {});
    ADD_FAILURE() << "on_change took a condition sgd refuses";
  } catch (const ClientError& e) {
    EXPECT_NE(std::string(e.what()).find("on_top_of relates two objects"), std::string::npos) << e.what();
  }
  std::vector<std::pair<bool, std::uint64_t>> flips;
  EXPECT_FALSE(client.on_change("held", "exists ?x (held(?x))",
                                [&](bool holds, std::uint64_t event) { flips.emplace_back(holds, event); }));
  bool failed_once = false;  // called first: the conditions topic lists watches by name
  EXPECT_FALSE(client.on_change("a_fails_once", "exists ?x (held(?x))", [&](bool, std::uint64_t) {
    if (!failed_once) {
      failed_once = true;
      throw std::runtime_error("a callback failed");
    }
  }));

  // The scene plays while the client waits for the tower: it comes true.
  Background source(publish_command(cell));
  a = client.wait_for("on_top_of(cone_1, cube_1), on_top_of(cube_1, cube_2)", std::chrono::seconds(20));
  ASSERT_TRUE(a.understood) << a.error;
  EXPECT_TRUE(a.holds) << a.explanation;
  EXPECT_GT(a.event_number, 0u);
  EXPECT_FALSE(client.check("on_top_of(cone_1, cube_1)", a.event_number - 1).holds);
  ASSERT_EQ(source.wait_exit(std::chrono::seconds(20)), 0) << source.err();
  // A failed check at the newest event comes with its reasons.
  a = client.check("not on_top_of(cone_1, cube_1), on_top_of(cube_1, cone_1)");
  ASSERT_TRUE(a.understood) << a.error;
  ASSERT_EQ(a.reasons.size(), 2u) << a.explanation;
  // In the condition's order: the cone on cube_1 must not be, and is (its
  // gap within the destroy threshold); a cube is never on a cone.
  EXPECT_EQ(a.reasons[0].atom, "on_top_of(cone_1, cube_1)");
  EXPECT_FALSE(a.reasons[0].must_hold);
  EXPECT_NE(a.reasons[0].why.find("gap "), std::string::npos) << a.reasons[0].why;
  EXPECT_EQ(a.reasons[1].atom, "on_top_of(cube_1, cone_1)");
  EXPECT_TRUE(a.reasons[1].must_hold);
  EXPECT_EQ(a.reasons[1].why, "the cell's tables do not admit on_top_of for a cube and a cone");

  // held: the gripper takes cube_1, lets it go, takes the cone, lets it go —
  // four flips, called back from poll(), each at its event. A callback
  // called before held's throws once: poll() passes it on and loses no flip.
  int thrown = 0;
  ASSERT_TRUE(eventually(
      [&] {
        try {
          client.poll(std::chrono::milliseconds(100));
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "a callback failed");
          ++thrown;
        }
        return flips.size() >= 4;
      },
      std::chrono::seconds(10)));
  EXPECT_EQ(thrown, 1);
  ASSERT_EQ(flips.size(), 4u);
  for (std::size_t i = 0; i < flips.size(); ++i) {
    EXPECT_EQ(flips[i].first, i % 2 == 0) << "flip " << i;
    EXPECT_EQ(client.check("exists ?x (held(?x))", flips[i].second).holds, flips[i].first) << "flip " << i;
    if (i > 0) {
      EXPECT_LT(flips[i - 1].second, flips[i].second);
    }
  }
  EXPECT_TRUE(client.remove_watch("held"));
  EXPECT_FALSE(client.remove_watch("held"));
  EXPECT_EQ(client.poll(std::chrono::milliseconds(0)), 0u);

  // A cell name DDS cannot carry, a DDS config that is not there.
  EXPECT_THROW(Client("bad/cell", std::filesystem::path(kDds)), ClientError);
  try {
    Client bad(cell, std::filesystem::path("/nonexistent.xml"));
    ADD_FAILURE() << "a client with a DDS config that is not there";
  } catch (const ClientError& e) {
    EXPECT_TRUE(e.bad_config()) << e.what();
  }
}

}  // namespace
}  // namespace sg::test
