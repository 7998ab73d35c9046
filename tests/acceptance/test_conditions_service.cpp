// sgd's check and watch services and its conditions topic, end to end over
// DDS in separate processes: sgd, a pose source (sg-sim --publish), and a
// client made of sg's ServiceClient (the rmw_cyclonedds way: the request
// header, the clientid) or sg watch.

#include <unistd.h>

#include <map>
#include <thread>

#include "sg/dds/dds_edge.hpp"
#include "cell_fixture.hpp"
#include "condition_service.hpp"
#include "sg/dds/service.hpp"
#include "thesis_states.hpp"

namespace sg::test {
namespace {

const std::string kDds = std::string(SG_SOURCE_CONFIG_DIR) + "/dds/loopback.xml";

std::string cell_for(const std::string& test) { return "tc_" + test + "_" + std::to_string(getpid()); }

// sgd on the thesis cell as shipped: its actions are the file its
// [cell] actions names.
std::string sgd_command(const std::string& cell, const std::string& flags = "") {
  return bin("sgd") + " --cell " + cell + " --dds-config " + shell_quoted(kDds) + " " + flags;
}
std::string publish_command(const std::string& scenario, const std::string& cell, double speed) {
  return bin("sg-sim") + " --scenario " + shell_quoted(scenario_path(scenario)) + " --publish --cell " + cell +
         " --speed " + std::to_string(speed) + " --dds-config " + shell_quoted(kDds);
}
std::string watch_command(const std::string& cell, const std::string& condition, double timeout_s) {
  return bin("sg") + " watch " + cell + " '" + condition + "' --timeout " + std::to_string(timeout_s) +
         " --dds-config " + shell_quoted(kDds);
}

// A check's reply, copied out.
struct Reply {
  bool understood = false, holds = false;
  std::string error, explanation;
  std::uint64_t event_number = 0, oldest = 0, newest = 0, binding_count = 0;
  std::vector<std::string> variables;
  std::vector<std::vector<std::string>> bindings;
  std::vector<std::string> missing;
  std::vector<std::pair<std::string, bool>> literals;
  std::map<std::string, std::string> reasons;  // atom -> why
};

Reply copy(const sg_msgs_srv_dds__Check_Response_& r) {
  Reply out;
  out.understood = r.understood_;
  out.holds = r.holds_;
  out.error = dds::text_of(r.error_);
  out.explanation = dds::text_of(r.explanation_);
  out.event_number = r.event_number_;
  out.oldest = r.oldest_event_number_;
  out.newest = r.newest_event_number_;
  out.binding_count = r.binding_count_;
  for (std::uint32_t i = 0; i < r.variables_._length; ++i) out.variables.emplace_back(r.variables_._buffer[i]);
  for (std::uint32_t i = 0; i < r.bindings_._length; ++i) {
    auto& b = out.bindings.emplace_back();
    for (std::uint32_t j = 0; j < r.bindings_._buffer[i].values_._length; ++j) {
      b.emplace_back(r.bindings_._buffer[i].values_._buffer[j]);
    }
  }
  for (std::uint32_t i = 0; i < r.missing_._length; ++i) out.missing.emplace_back(r.missing_._buffer[i]);
  for (std::uint32_t i = 0; i < r.literals_._length; ++i) {
    out.literals.emplace_back(r.literals_._buffer[i].text_, r.literals_._buffer[i].holds_);
  }
  for (std::uint32_t i = 0; i < r.reasons_._length; ++i) {
    out.reasons[std::string(dds::text_of(r.reasons_._buffer[i].atom_))] = dds::text_of(r.reasons_._buffer[i].why_);
  }
  return out;
}

// One watch as the conditions topic says it.
struct WatchSeen {
  bool holds = false, flipped = false;
  std::uint64_t since = 0;
};
struct ConditionsSeen {
  std::uint64_t event_number = 0;
  std::map<std::string, WatchSeen> watches;
  std::vector<std::string> added, removed;
};

class Client {
 public:
  explicit Client(const std::string& cell) : participant_(make(cell)) {
    auto c = dds::ServiceClient::create(*participant_, dds::Topic::kCheckRequest, dds::Topic::kCheckReply);
    auto w = dds::ServiceClient::create(*participant_, dds::Topic::kWatchRequest, dds::Topic::kWatchReply);
    if (!c || !w) throw std::runtime_error("no service client");
    check_.emplace(std::move(*c));
    watch_.emplace(std::move(*w));
    conditions_ = *participant_->reader(dds::Topic::kConditions, 256);  // every message, not the newest only
    status_ = *participant_->reader(dds::Topic::kStatus);
    if (!check_->wait_for_service(std::chrono::seconds(15)) || !watch_->wait_for_service(std::chrono::seconds(15))) {
      throw std::runtime_error("no check/watch service of cell " + cell);
    }
  }

  Reply check(const std::string& condition, std::uint64_t event = 0, const std::string& action = "",
              std::vector<std::string> args = {}, bool post = false) {
    sg_msgs_srv_dds__Check_Request_ req{};
    req.condition_ = const_cast<char*>(condition.c_str());
    dds::copy_string(req.action_, action);
    std::vector<std::array<char, 64>> a(args.size());
    for (std::size_t i = 0; i < args.size(); ++i) std::memcpy(a[i].data(), args[i].data(), args[i].size());
    req.args_ = {static_cast<uint32_t>(a.size()), static_cast<uint32_t>(a.size()),
                 reinterpret_cast<char(*)[64]>(a.data()), false};
    req.post_ = post;
    req.event_number_ = event;
    const auto seq = check_->send(req);
    Reply out;
    const bool got = seq && check_->take_reply<sg_msgs_srv_dds__Check_Response_>(
                                *seq, std::chrono::seconds(5),
                                [&](const sg_msgs_srv_dds__Check_Response_& r) { out = copy(r); });
    if (!got) throw std::runtime_error("no reply to the check of " + condition);
    return out;
  }

  // The watch service's reply: accepted, error, holds.
  std::tuple<bool, std::string, bool> watch(bool add, const std::string& name, const std::string& condition = "") {
    sg_msgs_srv_dds__Watch_Request_ req{};
    req.operation_ = add ? sg_msgs_srv_dds__Watch_Request_Constants_ADD_ : sg_msgs_srv_dds__Watch_Request_Constants_REMOVE_;
    dds::copy_string(req.name_, name);
    req.condition_ = const_cast<char*>(condition.c_str());
    const auto seq = watch_->send(req);
    std::tuple<bool, std::string, bool> out;
    const bool got = seq && watch_->take_reply<sg_msgs_srv_dds__Watch_Response_>(
                                *seq, std::chrono::seconds(5), [&](const sg_msgs_srv_dds__Watch_Response_& r) {
                                  out = {r.accepted_, std::string(dds::text_of(r.error_)), r.holds_};
                                });
    if (!got) throw std::runtime_error("no reply to the watch request " + name);
    return out;
  }

  // The conditions messages that came since the last call.
  std::vector<ConditionsSeen> conditions() {
    std::vector<ConditionsSeen> out;
    dds::take_each<sg_msgs_msg_dds__Conditions_>(conditions_, [&](const sg_msgs_msg_dds__Conditions_& m) {
      ConditionsSeen c;
      c.event_number = m.event_number_;
      for (std::uint32_t i = 0; i < m.watches_._length; ++i) {
        const auto& w = m.watches_._buffer[i];
        c.watches[w.name_] = {w.holds_, w.flipped_, w.since_event_number_};
      }
      for (std::uint32_t i = 0; i < m.added_._length; ++i) c.added.emplace_back(m.added_._buffer[i]);
      for (std::uint32_t i = 0; i < m.removed_._length; ++i) c.removed.emplace_back(m.removed_._buffer[i]);
      out.push_back(std::move(c));
    });
    return out;
  }

  // The newest status: requests refused, watches, watches refused, cycles.
  std::optional<std::array<std::uint64_t, 5>> status() {
    std::optional<std::array<std::uint64_t, 5>> out;
    dds::take_each<sg_msgs_msg_dds__Status_>(status_, [&](const sg_msgs_msg_dds__Status_& s) {
      out = {s.requests_refused_, s.watches_, s.watches_refused_, s.cycles_, s.requests_answered_};
    });
    return out;
  }

  [[nodiscard]] const dds::Participant& participant() const { return *participant_; }

 private:
  static std::unique_ptr<dds::Participant> make(const std::string& cell) {
    auto p = dds::Participant::create(std::filesystem::path(kDds), cell);
    if (!p) throw std::runtime_error(p.error().message);
    return std::make_unique<dds::Participant>(std::move(*p));
  }
  std::unique_ptr<dds::Participant> participant_;
  std::optional<dds::ServiceClient> check_, watch_;
  dds_entity_t conditions_ = 0, status_ = 0;
};

TEST(ConditionService, ChecksAreAnsweredAtTheNewestEventAndAtEarlierOnes) {
  const std::string cell = cell_for("check");
  Background sgd(sgd_command(cell, "--history 3"));
  Client client(cell);
  // Before any pose: the empty graph at event 0.
  Reply r = client.check("exists ?x:cube (upright(?x))");
  ASSERT_TRUE(r.understood) << r.error;
  EXPECT_FALSE(r.holds);
  EXPECT_EQ(r.event_number, 0u);

  ASSERT_EQ(run(publish_command("thesis_test1_stacking.toml", cell, 10)).exit_code, 0);
  ASSERT_TRUE(eventually([&] { return client.check("on_top_of(cone_1, cube_1)").holds; }, std::chrono::seconds(10)));
  r = client.check("on_top_of(?x, ?y)");
  ASSERT_TRUE(r.understood) << r.error;
  EXPECT_TRUE(r.holds);
  EXPECT_EQ(r.variables, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(r.binding_count, 2u);
  ASSERT_EQ(r.bindings.size(), 2u);
  EXPECT_GE(r.newest, 5u);  // the stacking's five changes at least
  EXPECT_EQ(r.event_number, r.newest);
  EXPECT_EQ(r.oldest, r.newest - 3);
  const std::uint64_t newest = r.newest;

  // At the oldest event kept the cone was not on the cube yet (it is
  // placed at the last event); what is missing is said.
  r = client.check("on_top_of(cone_1, cube_1)", newest - 3);
  ASSERT_TRUE(r.understood) << r.error;
  EXPECT_FALSE(r.holds);
  EXPECT_EQ(r.event_number, newest - 3);
  EXPECT_EQ(r.missing, std::vector<std::string>{"on_top_of(cone_1, cube_1)"});
  ASSERT_EQ(r.literals.size(), 1u);
  EXPECT_FALSE(r.literals[0].second);
  EXPECT_TRUE(r.reasons.empty());  // measured only for the newest event: the poses of then are gone

  // At the newest event, why not in the deciding plugin's numbers, measured
  // on sgd's cycle thread: the cone rests on cube_1 (its gap within the
  // destroy threshold), and the cell's tables admit nothing on a gripper or
  // a cone.
  r = client.check("on_top_of(cube_1, cone_1), not on_top_of(cone_1, cube_1), on_top_of(cone_1, gripper_1)");
  ASSERT_TRUE(r.understood) << r.error;
  EXPECT_FALSE(r.holds);
  EXPECT_EQ(r.reasons.size(), 3u) << r.explanation;
  EXPECT_NE(r.reasons["on_top_of(cone_1, cube_1)"].find("gap "), std::string::npos) << r.explanation;
  EXPECT_NE(r.reasons["on_top_of(cone_1, cube_1)"].find(" (destroy)"), std::string::npos) << r.explanation;
  EXPECT_EQ(r.reasons["on_top_of(cone_1, gripper_1)"],
            "the cell's tables do not admit on_top_of for a cone and a gripper");
  EXPECT_EQ(r.reasons["on_top_of(cube_1, cone_1)"], "the cell's tables do not admit on_top_of for a cube and a cone");
  EXPECT_NE(r.explanation.find("present, must not be: on_top_of(cone_1, cube_1) \u2014 gap "), std::string::npos)
      << r.explanation;

  // Older than the history: refused, naming the oldest there is.
  r = client.check("on_top_of(cone_1, cube_1)", newest - 4);
  EXPECT_FALSE(r.understood);
  EXPECT_NE(r.error.find("the oldest it can answer at is " + std::to_string(newest - 3)), std::string::npos) << r.error;
  r = client.check("on_top_of(cone_1, cube_1)", newest + 1);
  EXPECT_FALSE(r.understood);
  EXPECT_NE(r.error.find("has not happened yet"), std::string::npos) << r.error;

  // A parse error: the column, the text, a caret.
  r = client.check("on_top_of(cone_1, cube_1), holdin(gripper_1, _)");
  EXPECT_FALSE(r.understood);
  EXPECT_NE(r.error.find(":28: unknown relation 'holdin' (did you mean 'holding'?)"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("\n  on_top_of(cone_1, cube_1), holdin(gripper_1, _)\n                             ^~~~~~"),
            std::string::npos)
      << r.error;

  // The cell's actions: the cone stacked on cube_1 and released is the
  // post of stack(cone_1, cube_1, gripper_1); its pre no longer holds.
  r = client.check("", 0, "stack", {"cone_1", "cube_1", "gripper_1"}, true);
  ASSERT_TRUE(r.understood) << r.error;
  EXPECT_TRUE(r.holds) << r.explanation;
  r = client.check("", 0, "stack", {"cone_1", "cube_1"}, false);  // the gripper left free
  ASSERT_TRUE(r.understood) << r.error;
  EXPECT_FALSE(r.holds) << r.explanation;
  EXPECT_NE(r.explanation.find("missing: holding(gripper_1, cone_1)"), std::string::npos) << r.explanation;
  r = client.check("", 0, "stack", {"cone_1", "cube_1", "gripper_1", "cube_2"}, false);
  EXPECT_FALSE(r.understood);
  EXPECT_NE(r.error.find("stack takes at most 3 arguments, stack(?x, ?y:cube, ?g:gripper), not 4"), std::string::npos)
      << r.error;
  r = client.check("", 0, "stakc");
  EXPECT_FALSE(r.understood);
  EXPECT_NE(r.error.find("no action 'stakc'"), std::string::npos) << r.error;
}

TEST(ConditionService, WatchesFlipAtTheirEventsAndALateJoinerLearnsEveryTruth) {
  const std::string cell = cell_for("watch");
  // The thesis actions with a watch of the config's own beside them.
  TempDir dir;
  const std::filesystem::path actions = dir / "actions.toml";
  std::ofstream(actions) << read_text(source_config_dir() / "thesis_actions.toml")
                         << "\n[[watch]]\nname = \"tower_built\"\n"
                            "condition = \"on_top_of(cone_1, cube_1), on_top_of(cube_1, cube_2)\"\n";
  Background sgd(sgd_command(cell, "--actions " + shell_quoted(actions)));
  Client client(cell);
  auto [accepted, error, holds] = client.watch(true, "cone_on_cube", "on_top_of(cone_1, cube_1)");
  ASSERT_TRUE(accepted) << error;
  EXPECT_FALSE(holds);
  std::tie(accepted, error, holds) = client.watch(true, "held", "exists ?x (held(?x))");
  ASSERT_TRUE(accepted) << error;
  std::tie(accepted, error, holds) = client.watch(true, "held", "open(gripper_1)");
  EXPECT_FALSE(accepted);
  EXPECT_NE(error.find("a watch named 'held' is already set"), std::string::npos) << error;
  std::tie(accepted, error, holds) = client.watch(true, "bad", "on_top_of(cone_1)");
  EXPECT_FALSE(accepted);
  EXPECT_NE(error.find("watch 'bad':1: on_top_of relates two objects"), std::string::npos) << error;

  ASSERT_EQ(run(publish_command("thesis_test1_stacking.toml", cell, 10)).exit_code, 0);
  std::vector<ConditionsSeen> seen;
  ASSERT_TRUE(eventually(
      [&] {
        for (auto& c : client.conditions()) seen.push_back(std::move(c));
        return !seen.empty() && seen.back().watches["cone_on_cube"].holds;
      },
      std::chrono::seconds(10)));
  ASSERT_TRUE(eventually(
      [&] {
        for (auto& c : client.conditions()) seen.push_back(std::move(c));
        return !seen.back().watches["held"].holds;
      },
      std::chrono::seconds(5)));
  // held: true when the gripper takes cube_1, false when it lets it go, true
  // with the cone, false when the cone is placed: four flips, each at its
  // event, and a check at the event before each says the opposite.
  std::vector<std::pair<std::uint64_t, bool>> held_flips;
  for (ConditionsSeen& c : seen) {
    if (c.watches["held"].flipped) held_flips.emplace_back(c.event_number, c.watches["held"].holds);
  }
  ASSERT_EQ(held_flips.size(), 4u);
  EXPECT_EQ(held_flips[0].second, true);
  EXPECT_EQ(held_flips[1].second, false);
  EXPECT_EQ(held_flips[2].second, true);
  EXPECT_EQ(held_flips[3].second, false);
  for (const auto& [event, truth] : held_flips) {
    EXPECT_EQ(client.check("exists ?x (held(?x))", event).holds, truth) << "at event " << event;
    EXPECT_EQ(client.check("exists ?x (held(?x))", event - 1).holds, !truth) << "at event " << event - 1;
  }
  // The cone is placed (cone_on_cube flips) before the gripper opens.
  std::uint64_t placed = 0;
  for (ConditionsSeen& c : seen) {
    if (c.watches["cone_on_cube"].flipped) placed = c.event_number;
  }
  ASSERT_GT(placed, 0u);
  EXPECT_EQ(seen.back().watches.at("cone_on_cube").since, placed);
  // The config's watch came true with the tower, at the same event.
  EXPECT_TRUE(seen.back().watches.at("tower_built").holds);
  EXPECT_EQ(seen.back().watches.at("tower_built").since, placed);
  EXPECT_LT(placed, held_flips[3].first);

  // A late joiner gets the newest message at once: every watch, its truth.
  Client late(cell);
  std::vector<ConditionsSeen> first;
  ASSERT_TRUE(eventually([&] { return !(first = late.conditions()).empty(); }, std::chrono::seconds(5)));
  EXPECT_TRUE(first.back().watches.at("cone_on_cube").holds);
  EXPECT_FALSE(first.back().watches.at("held").holds);
  EXPECT_EQ(first.back().watches.at("held").since, held_flips[3].first);

  std::tie(accepted, error, holds) = late.watch(false, "held");
  EXPECT_TRUE(accepted) << error;
  std::tie(accepted, error, holds) = late.watch(false, "held");
  EXPECT_FALSE(accepted);
  EXPECT_NE(error.find("no watch 'held'"), std::string::npos) << error;
}

TEST(ConditionService, AWatchBeyondTheCapacityIsRefusedAndCountedAndAGoneClientsWatchesGo) {
  const std::string cell = cell_for("capacity");
  Background sgd(sgd_command(cell, "--watch-capacity 2"));
  Client observer(cell);
  {
    Client client(cell);
    EXPECT_TRUE(std::get<0>(client.watch(true, "a", "open(gripper_1)")));
    EXPECT_TRUE(std::get<0>(client.watch(true, "b", "closed(gripper_1)")));
    const auto [accepted, error, holds] = client.watch(true, "c", "upright(cube_1)");
    EXPECT_FALSE(accepted);
    EXPECT_NE(error.find("the watch set is full (2 watches)"), std::string::npos) << error;
    std::optional<std::array<std::uint64_t, 5>> st;
    ASSERT_TRUE(eventually(
        [&] {
          if (auto s = observer.status()) st = s;
          return st && (*st)[2] == 1;
        },
        std::chrono::seconds(5)));
    EXPECT_EQ((*st)[1], 2u);  // watches
  }
  // The client is gone: its watches are removed, and the topic says so.
  std::vector<std::string> removed;
  ASSERT_TRUE(eventually(
      [&] {
        for (const ConditionsSeen& c : observer.conditions()) {
          removed.insert(removed.end(), c.removed.begin(), c.removed.end());
        }
        return removed.size() == 2;
      },
      std::chrono::seconds(5)));
  EXPECT_EQ(removed, (std::vector<std::string>{"a", "b"}));
}

// The check replies to client `guid` that came, by sequence number: true
// for a refusal ("sgd is busy").
void take_replies(dds_entity_t reader, dds_instance_handle_t guid, std::map<std::int64_t, bool>& replies) {
  dds::take_each<sg_msgs_srv_dds__Check_Response_>(reader, [&](const sg_msgs_srv_dds__Check_Response_& r) {
    if (r.rmw_client_guid_ == guid) {
      replies[r.rmw_sequence_number_] = !r.understood_ && dds::text_of(r.error_).find("sgd is busy") == 0;
    }
  });
}

TEST(ConditionService, AFloodOfRequestsIsRefusedAndCountedAndTheCycleGoesOn) {
  const std::string cell = cell_for("flood");
  Background sgd(sgd_command(cell, "--request-queue 2"));
  Client client(cell);
  // A writer of its own, keep-all, so that the flood reaches sgd whole.
  const std::string user_data = dds::client_user_data(client.participant().handle(), 77);
  const dds_entity_t writer =
      *client.participant().writer(dds::Topic::kCheckRequest, dds::Participant::kKeepAll, user_data);
  const dds_entity_t reader = *client.participant().reader(dds::Topic::kCheckReply, dds::Participant::kKeepAll, user_data);
  ASSERT_TRUE(dds::wait_for_reader(writer, std::chrono::seconds(10)));
  dds_instance_handle_t guid = 0;
  dds_get_instance_handle(writer, &guid);
  std::optional<std::array<std::uint64_t, 5>> before;
  ASSERT_TRUE(eventually([&] { return (before = client.status()).has_value(); }, std::chrono::seconds(5)));
  constexpr int kFlood = 400;
  const std::string text = "exists ?x (exists ?y (on_top_of(?x, ?y)))";
  for (int i = 1; i <= kFlood; ++i) {
    sg_msgs_srv_dds__Check_Request_ req{};
    req.rmw_client_guid_ = guid;
    req.rmw_sequence_number_ = i;
    req.condition_ = const_cast<char*>(text.c_str());
    ASSERT_GE(dds_write(writer, &req), 0);
  }
  // Every request is answered or refused, by its sequence number.
  std::map<std::int64_t, bool> replies;  // seq: refused
  ASSERT_TRUE(eventually(
      [&] {
        take_replies(reader, guid, replies);
        return replies.size() == kFlood;
      },
      std::chrono::seconds(20)))
      << replies.size() << " replies";
  // Answered as they come while sgd keeps up, refused beyond its queue when
  // it falls behind (how many depends on the machine; the bound itself is
  // RequestsBeyondTheQueueAreRefusedAsBusyAndCounted's): never lost.
  std::uint64_t refused = 0;
  for (const auto& [seq, busy] : replies) refused += busy ? 1 : 0;
  EXPECT_LT(refused, static_cast<std::uint64_t>(kFlood));
  std::optional<std::array<std::uint64_t, 5>> after;
  ASSERT_TRUE(eventually(
      [&] {
        if (auto s = client.status()) after = s;
        return after && (*after)[0] == refused;
      },
      std::chrono::seconds(5)))
      << "status: requests_refused " << (after ? (*after)[0] : 0) << ", refused replies " << refused;
  EXPECT_EQ((*after)[4] - (*before)[4], static_cast<std::uint64_t>(kFlood) - refused);
  // The cycle thread went on counting cycles through it.
  EXPECT_GT((*after)[3], (*before)[3]);
}

// The request queue's bound, exactly: the service in this process on its
// own endpoints, ten requests waiting in its reader, one pass. sgd answers
// on the receive thread as requests come, so a flood over DDS fills the
// queue only when answering falls behind; here it is made to.
TEST(ConditionService, RequestsBeyondTheQueueAreRefusedAsBusyAndCounted) {
  const std::string cell = cell_for("queue");
  auto sgd_side = dds::Participant::create(std::filesystem::path(kDds), cell);
  ASSERT_TRUE(sgd_side) << sgd_side.error().message;
  auto requests = sgd_side->reader(dds::Topic::kCheckRequest, 1024);
  auto replies = sgd_side->writer(dds::Topic::kCheckReply);
  auto watch_requests = sgd_side->reader(dds::Topic::kWatchRequest, 1024);
  auto watch_replies = sgd_side->writer(dds::Topic::kWatchReply);
  auto conditions = sgd_side->writer(dds::Topic::kConditions);
  ASSERT_TRUE(requests && replies && watch_requests && watch_replies && conditions);
  service::ConditionLimits limits;
  limits.queue_capacity = 2;
  service::ConditionService svc(immediate_thesis_model(), {*requests, *replies, *watch_requests, *watch_replies, *conditions},
                                42, limits);

  // A client of its own, keep-all, as the flood's.
  auto client_side = dds::Participant::create(std::filesystem::path(kDds), cell);
  ASSERT_TRUE(client_side) << client_side.error().message;
  const std::string user_data = dds::client_user_data(client_side->handle(), 78);
  const dds_entity_t writer = *client_side->writer(dds::Topic::kCheckRequest, dds::Participant::kKeepAll, user_data);
  const dds_entity_t reader = *client_side->reader(dds::Topic::kCheckReply, dds::Participant::kKeepAll, user_data);
  ASSERT_TRUE(dds::wait_for_reader(writer, std::chrono::seconds(10)));
  ASSERT_TRUE(dds::wait_for_reader(*replies, std::chrono::seconds(10)));
  dds_instance_handle_t guid = 0;
  dds_get_instance_handle(writer, &guid);
  constexpr int kSent = 10;
  const std::string text = "exists ?x (open(?x))";
  for (int i = 1; i <= kSent; ++i) {
    sg_msgs_srv_dds__Check_Request_ req{};
    req.rmw_client_guid_ = guid;
    req.rmw_sequence_number_ = i;
    req.condition_ = const_cast<char*>(text.c_str());
    ASSERT_GE(dds_write(writer, &req), 0);
  }
  // All ten in the service's reader before the one pass that takes them.
  ASSERT_TRUE(eventually(
      [&] {
        void* samples[kSent + 1] = {nullptr};
        dds_sample_info_t infos[kSent + 1];
        const dds_return_t n = dds_read(*requests, samples, infos, kSent + 1, kSent + 1);
        if (n > 0) dds_return_loan(*requests, samples, n);
        return n == kSent;
      },
      std::chrono::seconds(10)));
  svc.serve();
  EXPECT_EQ(svc.refused(), static_cast<std::uint64_t>(kSent) - limits.queue_capacity);
  // The two queued are answered (once the client can take them), the rest
  // were told at once.
  std::map<std::int64_t, bool> seen;  // seq: busy
  ASSERT_TRUE(eventually(
      [&] {
        svc.serve();
        take_replies(reader, guid, seen);
        return seen.size() == kSent;
      },
      std::chrono::seconds(10)))
      << seen.size() << " replies";
  int busy = 0, answered = 0;
  for (const auto& [seq, b] : seen) (b ? busy : answered) += 1;
  EXPECT_EQ(busy, kSent - 2);
  EXPECT_EQ(answered, 2);
  EXPECT_EQ(svc.answered(), 2u);
}

TEST(SgWatch, ExitsZeroWhenItHoldsOneAtTheTimeoutAndTwoOnBadInput) {
  const std::string cell = cell_for("sg_watch");
  Background sgd(sgd_command(cell));
  Client client(cell);  // sgd serves
  Background source(publish_command("static_tower.toml", cell, 1));
  // Waits for the tower, then holds: exit 0 with the bindings.
  ProcessResult r = run_with_timeout(watch_command(cell, "on_top_of(?x, cube_2), open(gripper_1)", 20),
                                     std::chrono::seconds(30));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("holds, 1 binding\n  ?x = cube_3"), std::string::npos) << r.out;
  // Never holds: exit 1 at the timeout, saying what is missing.
  r = run_with_timeout(watch_command(cell, "on_top_of(cube_1, cube_3)", 1), std::chrono::seconds(10));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.out.find("missing: on_top_of(cube_1, cube_3) \u2014 "), std::string::npos) << r.out;  // and why
  EXPECT_NE(r.err.find("timed out"), std::string::npos) << r.err;
  // A parse error: exit 2, the column and a caret.
  r = run_with_timeout(watch_command(cell, "on_top_of(cube_1 cube_3)", 5), std::chrono::seconds(10));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("^"), std::string::npos) << r.err;
  // A bad cell name, a DDS config that is not there: exit 2.
  r = run_with_timeout(watch_command("bad/cell", "open(gripper_1)", 1), std::chrono::seconds(10));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_with_timeout(bin("sg") + " watch " + cell + " 'open(gripper_1)' --dds-config /nonexistent.xml",
                       std::chrono::seconds(10));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  // No sgd for the cell: exit 1, said.
  r = run_with_timeout(watch_command(cell + "_none", "open(gripper_1)", 1), std::chrono::seconds(10));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("no sgd serves cell"), std::string::npos) << r.err;
  // No watch of sg watch's is left behind.
  std::optional<std::array<std::uint64_t, 5>> st;
  ASSERT_TRUE(eventually(
      [&] {
        if (auto s = client.status()) st = s;
        return st && (*st)[1] == 0;
      },
      std::chrono::seconds(5)));
}

}  // namespace
}  // namespace sg::test
