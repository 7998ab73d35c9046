// sgd's condition checks and watches without DDS traffic: the rmw request
// header and client id, the request queue's bound, the event history a
// check is answered from, and watches flipping as events change the graph.

#include <gtest/gtest.h>

#include <cstring>
#include <thread>

#include "cell_fixture.hpp"
#include "condition_service.hpp"
#include "sg/conditions/watch.hpp"
#include "sg/dds/service.hpp"

namespace sg::service {
namespace {

const CellModel& thesis() { return test::immediate_thesis_model(); }

RelationId rel(std::string_view name) { return *thesis().find_relation(name); }
TypeId type(std::string_view name) { return *thesis().find_type(name); }

Fact on_top(std::string x, std::string y) { return {std::move(x), type("cube"), rel("on_top_of"), std::move(y), type("cube")}; }
Fact open_gripper() { return {"gripper_1", type("gripper"), rel("open"), "gripper_1", type("gripper")}; }

cond::Condition parse(std::string_view text) {
  cond::Problem p;
  auto c = cond::parse_condition(text, thesis(), &p);
  if (!c) throw std::runtime_error(cond::describe(p, text, "test"));
  return std::move(*c);
}

bool holds(const cond::Graph& g, std::string_view text) { return cond::evaluate(parse(text), g).holds; }

TEST(RequestHeader, TheReplyCarriesTheRequestsClientAndSequenceNumber) {
  sg_msgs_srv_dds__Check_Request_ req{};
  req.rmw_client_guid_ = 0x0123456789abcdefULL;
  req.rmw_sequence_number_ = 42;
  const dds::RequestHeader h = dds::header_of(req);
  EXPECT_EQ(h.client_guid, 0x0123456789abcdefULL);
  EXPECT_EQ(h.sequence_number, 42);
  sg_msgs_srv_dds__Check_Response_ reply{};
  dds::set_header(reply, h);
  EXPECT_EQ(reply.rmw_client_guid_, req.rmw_client_guid_);
  EXPECT_EQ(reply.rmw_sequence_number_, req.rmw_sequence_number_);
}

TEST(RequestHeader, IsTheFirstSixteenBytesOfEveryRequestAndReplyAsRmwCycloneddsLaysThemOut) {
  // rmw_cyclonedds's cdds_request_header_t {uint64 guid; int64 seq;} comes
  // first, then the message: in sg's types the two leading members.
  EXPECT_EQ(offsetof(sg_msgs_srv_dds__Check_Request_, rmw_client_guid_), 0u);
  EXPECT_EQ(offsetof(sg_msgs_srv_dds__Check_Request_, rmw_sequence_number_), 8u);
  EXPECT_EQ(offsetof(sg_msgs_srv_dds__Watch_Response_, rmw_sequence_number_), 8u);
  EXPECT_STREQ(sg_msgs_srv_dds__Check_Request__desc.m_typename, "sg_msgs::srv::dds_::Check_Request_");
  EXPECT_STREQ(sg_msgs_srv_dds__Check_Response__desc.m_typename, "sg_msgs::srv::dds_::Check_Response_");
  EXPECT_STREQ(sg_msgs_srv_dds__Watch_Request__desc.m_typename, "sg_msgs::srv::dds_::Watch_Request_");
}

TEST(ServiceTopics, AreNamedAsRmwCycloneddsNamesAServicesTopics) {
  EXPECT_EQ(dds::topic_name(dds::Topic::kCheckRequest, "c1"), "rq/sg/c1/checkRequest");
  EXPECT_EQ(dds::topic_name(dds::Topic::kCheckReply, "c1"), "rr/sg/c1/checkReply");
  EXPECT_EQ(dds::topic_name(dds::Topic::kWatchRequest, "c1"), "rq/sg/c1/watchRequest");
  EXPECT_EQ(dds::topic_name(dds::Topic::kWatchReply, "c1"), "rr/sg/c1/watchReply");
  EXPECT_EQ(dds::topic_name(dds::Topic::kConditions, "c1"), "rt/sg/c1/conditions");
  EXPECT_EQ(dds::ros_topic_name(dds::Topic::kCheckRequest, "c1"), "/sg/c1/check");
  EXPECT_EQ(dds::ros_topic_name(dds::Topic::kWatchReply, "c1"), "/sg/c1/watch");
}

TEST(ClientId, IsWrittenAsRmwWritesIt) {
  std::array<std::uint8_t, 16> id{};
  id[0] = 0x01;
  id[1] = 0x0f;
  id[2] = 0x10;
  id[15] = 0xff;
  EXPECT_EQ(dds::client_id_text(id), " 1.f.10.0.0.0.0.0.0.0.0.0.0.0.0.ff");
  id[0] = 0xab;
  EXPECT_EQ(dds::client_id_text(id).substr(0, 3), "ab.");
}

TEST(ClientId, IsReadFromUserDataAsRmwReadsIt) {
  EXPECT_EQ(dds::user_data_value("clientid=01.2.3;", "clientid"), "01.2.3");
  EXPECT_EQ(dds::user_data_value("typehash=RIHS01_ab;clientid=x.y;", "clientid"), "x.y");
  EXPECT_EQ(dds::user_data_value("serviceid=1;", "clientid"), std::nullopt);
  EXPECT_EQ(dds::user_data_value("clientid=unterminated", "clientid"), std::nullopt);
  EXPECT_EQ(dds::user_data_value("", "clientid"), std::nullopt);
}

TEST(RequestQueue, HoldsAtMostItsCapacityInOrderAndCountsWhatItRefuses) {
  dds::BoundedQueue<int> q(3);
  for (int i = 1; i <= 5; ++i) q.push(i);
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.refused(), 2u);
  EXPECT_EQ(q.pop(), 1);
  EXPECT_TRUE(q.push(6));
  EXPECT_FALSE(q.push(7));
  EXPECT_EQ(q.refused(), 3u);
  EXPECT_EQ(q.pop(), 2);
  EXPECT_EQ(q.pop(), 3);
  EXPECT_EQ(q.pop(), 6);
  EXPECT_EQ(q.pop(), std::nullopt);
}

TEST(GraphHistory, RebuildsTheGraphAtAnEarlierEvent) {
  GraphHistory h(thesis(), 8);
  h.add(open_gripper());
  h.add(on_top("cube_2", "cube_1"));
  h.end_event(1, 100);
  h.add(on_top("cube_3", "cube_2"));
  h.end_event(2, 200);
  h.remove(on_top("cube_3", "cube_2"));
  h.remove(open_gripper());
  h.end_event(3, 300);
  EXPECT_EQ(h.newest(), 3u);
  EXPECT_EQ(h.oldest(), 0u);
  EXPECT_FALSE(holds(h.graph_at(3), "on_top_of(cube_3, cube_2)"));
  EXPECT_TRUE(holds(h.graph_at(3), "on_top_of(cube_2, cube_1)"));
  EXPECT_TRUE(holds(h.graph_at(2), "on_top_of(cube_3, cube_2), open(gripper_1)"));
  EXPECT_TRUE(holds(h.graph_at(1), "open(gripper_1), not on_top_of(cube_3, cube_2)"));
  EXPECT_TRUE(holds(h.graph_at(0), "not exists ?x:cube (on_top_of(?x, _))"));
  EXPECT_EQ(h.stamp_ns(2), 200);
  // The objects and their types come with the triplets.
  EXPECT_TRUE(holds(h.graph_at(2), "exists ?g:gripper (open(?g))"));
}

TEST(GraphHistory, KeepsTheLastEventsOnlyAndStartsAgainAfterAReset) {
  GraphHistory h(thesis(), 2);
  for (std::uint64_t e = 1; e <= 5; ++e) {
    h.add(on_top("cube_" + std::to_string(e + 1), "cube_" + std::to_string(e)));
    h.end_event(e, static_cast<std::int64_t>(e));
  }
  EXPECT_EQ(h.oldest(), 3u);
  EXPECT_EQ(h.newest(), 5u);
  EXPECT_TRUE(holds(h.graph_at(3), "on_top_of(cube_4, cube_3), not on_top_of(cube_5, cube_4)"));
  h.reset();
  h.add(open_gripper());
  h.rebase(7, 70);  // event 6 was skipped: the whole graph stands at 7
  EXPECT_EQ(h.oldest(), 7u);
  EXPECT_EQ(h.newest(), 7u);
  EXPECT_TRUE(holds(h.graph_at(7), "open(gripper_1), not on_top_of(cube_2, cube_1)"));
  EXPECT_TRUE(h.objects_changed());
}

TEST(GraphHistory, AnAdditionOfWhatIsThereAlreadyIsNoChange) {
  GraphHistory h(thesis(), 4);
  h.add(open_gripper());
  h.end_event(1, 1);
  h.add(open_gripper());  // a reset's whole graph again, say
  h.add(on_top("cube_2", "cube_1"));
  h.end_event(2, 2);
  EXPECT_TRUE(holds(h.graph_at(1), "open(gripper_1), not on_top_of(cube_2, cube_1)"));
  EXPECT_EQ(h.changed_relations(), std::vector<RelationId>{rel("on_top_of")});
}

// The newest graph is kept, not rebuilt: an object is in it while a triplet
// names it, and an earlier event's graph is the same with the newer undone.
TEST(GraphHistory, KeepsTheNewestGraphWithTheObjectsItsTripletsName) {
  GraphHistory h(thesis(), 4);
  h.add(open_gripper());
  h.add(on_top("cube_2", "cube_1"));
  h.end_event(1, 1);
  EXPECT_EQ(h.graph().object_count(), 3u);
  h.remove(on_top("cube_2", "cube_1"));
  h.end_event(2, 2);
  EXPECT_TRUE(h.objects_changed());
  EXPECT_EQ(h.graph().object_count(), 1u) << "the cubes went with their only triplet";
  EXPECT_FALSE(h.graph().find("cube_2"));
  const cond::Graph before = h.graph_at(1);
  EXPECT_EQ(before.object_count(), 3u);
  EXPECT_TRUE(holds(before, "on_top_of(cube_2, cube_1)"));
  EXPECT_EQ(h.graph().object_count(), 1u) << "graph_at copies: the kept graph is as it was";
  h.add(on_top("cube_2", "cube_1"));  // back, numbered afresh
  h.end_event(3, 3);
  EXPECT_TRUE(holds(h.graph(), "on_top_of(cube_2, cube_1), open(gripper_1)"));
  EXPECT_TRUE(holds(h.graph_at(2), "not on_top_of(cube_2, cube_1)"));
}

TEST(GraphHistory, SaysWhatTheLastEventChanged) {
  GraphHistory h(thesis(), 4);
  h.add(open_gripper());
  h.end_event(1, 1);
  EXPECT_EQ(h.changed_relations(), std::vector<RelationId>{rel("open")});
  EXPECT_TRUE(h.objects_changed());
  h.add(on_top("cube_2", "cube_1"));
  h.end_event(2, 2);
  h.add(on_top("cube_1", "cube_2"));
  h.remove(on_top("cube_2", "cube_1"));
  h.end_event(3, 3);
  EXPECT_EQ(h.changed_relations(), std::vector<RelationId>{rel("on_top_of")});
  EXPECT_FALSE(h.objects_changed());  // the same two cubes
}

TEST(WatchSet, EvaluatesOnlyTheWatchesWhoseRelationsChangedAndReportsFlips) {
  cond::WatchSet w(thesis(), 2);
  const auto a = w.add("tower", parse("on_top_of(cube_2, cube_1)"));
  const auto b = w.add("open", parse("open(gripper_1)"));
  ASSERT_TRUE(a && b);
  EXPECT_FALSE(w.add("third", parse("open(gripper_1)")));  // full
  EXPECT_EQ(w.refused(), 1u);
  EXPECT_FALSE(w.add("tower", parse("open(gripper_1)")));  // name taken; not counted as full
  EXPECT_EQ(w.refused(), 1u);
  GraphHistory h(thesis(), 4);
  h.add(on_top("cube_2", "cube_1"));
  h.end_event(1, 1);
  const std::vector<RelationId> changed{rel("on_top_of")};
  // New watches are evaluated at their first update, whatever changed, and
  // each gives its first truth as a flip.
  EXPECT_EQ(w.update(h.graph_at(1), changed, false), 2u);
  ASSERT_EQ(w.flips().size(), 2u);
  EXPECT_EQ(w.flips()[0].watch, *a);
  EXPECT_TRUE(w.flips()[0].holds);
  EXPECT_EQ(w.flips()[1].watch, *b);
  EXPECT_FALSE(w.flips()[1].holds);
  EXPECT_TRUE(w.holds(*a));
  EXPECT_FALSE(w.holds(*b));
  // After that, only the watches on a changed relation are evaluated.
  h.remove(on_top("cube_2", "cube_1"));
  h.end_event(2, 2);
  EXPECT_EQ(w.update(h.graph_at(2), changed, false), 1u);
  ASSERT_EQ(w.flips().size(), 1u);
  EXPECT_EQ(w.flips()[0].watch, *a);
  EXPECT_FALSE(w.flips()[0].holds);
  EXPECT_TRUE(w.remove(*b));
  EXPECT_EQ(w.size(), 1u);
  EXPECT_TRUE(w.add("third", parse("open(gripper_1)")));
}

// The service with no DDS entities: its writes fail quietly, its state is
// what is checked.
TEST(ConditionService, ConfiguredWatchesFlipAsTheEventsChangeTheGraph) {
  ConditionService s(thesis(), {}, 7, ConditionLimits{});
  cond::CellConditions cell;
  cell.watches.push_back({"tower", parse("on_top_of(cube_2, cube_1)")});
  ASSERT_TRUE(s.configure(std::move(cell)));
  ASSERT_EQ(s.watches().size(), 1u);
  auto record = [](ChangeRecord::Kind kind, const Fact& f) {
    ChangeRecord r;
    r.kind = kind;
    r.relation = f.relation;
    r.subject_type = f.subject_type;
    r.object_type = f.object_type;
    std::memcpy(r.subject.data(), f.subject.data(), f.subject.size());
    std::memcpy(r.object.data(), f.object.data(), f.object.size());
    return r;
  };
  s.take(record(ChangeRecord::kAdded, open_gripper()));
  s.end_cycle(1, 1, 10);
  EXPECT_FALSE(s.watches().holds(0));
  s.take(record(ChangeRecord::kAdded, on_top("cube_2", "cube_1")));
  s.end_cycle(2, 2, 20);
  EXPECT_TRUE(s.watches().holds(0));
  s.take(record(ChangeRecord::kRemoved, on_top("cube_2", "cube_1")));
  s.end_cycle(3, 3, 30);
  EXPECT_FALSE(s.watches().holds(0));
  EXPECT_EQ(s.history().newest(), 3u);
  // The cubes stay in the graph (upright), so the tower's coming and going
  // reaches the watch as the event's triplets, not as objects changing.
  const auto upright = [](std::string id) { return Fact{id, type("cube"), rel("upright"), id, type("cube")}; };
  s.take(record(ChangeRecord::kAdded, upright("cube_1")));
  s.take(record(ChangeRecord::kAdded, upright("cube_2")));
  s.end_cycle(4, 4, 40);
  s.take(record(ChangeRecord::kAdded, on_top("cube_2", "cube_1")));
  s.end_cycle(5, 5, 50);
  EXPECT_FALSE(s.history().objects_changed());
  ASSERT_EQ(s.history().added_triplets().size(), 1u);
  EXPECT_TRUE(s.watches().holds(0));
  s.take(record(ChangeRecord::kRemoved, on_top("cube_2", "cube_1")));
  s.end_cycle(6, 6, 60);
  EXPECT_FALSE(s.history().objects_changed());
  ASSERT_EQ(s.history().removed_triplets().size(), 1u);
  EXPECT_FALSE(s.watches().holds(0));
}

TEST(ConditionService, RefusesAConfiguredWatchBeyondTheCapacity) {
  ConditionLimits limits;
  limits.watch_capacity = 1;
  ConditionService s(thesis(), {}, 7, limits);
  cond::CellConditions cell;
  cell.watches.push_back({"a", parse("open(gripper_1)")});
  cell.watches.push_back({"b", parse("open(gripper_1)")});
  const Expected<Ok> r = s.configure(std::move(cell));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("watch 'b'"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("full"), std::string::npos) << r.error().message;
}


// The reasons' measures, taken on the cycle thread (CycleLoop): what it
// answers is what sg::explain measures on the same scene, tag for tag; an
// object not in the cell is answered unmeasured, never dropped.
TEST(CycleMeasures, AreTheExplainOfTheCyclesSceneAndAnUnknownObjectIsAnsweredUnmeasured) {
  test::Cell cell;
  CycleLoop loop(cell.state(), 0.001, 64);
  // cube_2 on cube_1 with a 3 mm gap, the cone away on the table.
  const PoseSample samples[] = {{"cube_1", "cube", {0, 0, 0.025}}, {"cube_2", "cube", {0.005, 0, 0.078}},
                                {"cone_1", "cone", {0.3, 0, 0.04}}};
  for (const PoseSample& s : samples) ASSERT_TRUE(loop.mailbox().put(s, 1));
  ASSERT_TRUE(loop.mailbox().publish());
  ASSERT_TRUE(loop.start(rt::RealtimeRequest{}).has_value());
  for (int i = 0; i < 10000 && loop.counters().objects.load() < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_EQ(loop.counters().objects.load(), 3u);

  const auto request = [](std::uint64_t tag, std::string_view relation, std::string_view s, std::string_view o) {
    MeasureRequest q;
    q.tag = tag;
    q.relation = *thesis().find_relation(relation);
    std::memcpy(q.subject.data(), s.data(), s.size());
    std::memcpy(q.object.data(), o.data(), o.size());
    return q;
  };
  ASSERT_TRUE(loop.measure_requests().push(request(7, "on_top_of", "cube_2", "cube_1")));
  ASSERT_TRUE(loop.measure_requests().push(request(8, "on_top_of", "cone_1", "cube_1")));
  ASSERT_TRUE(loop.measure_requests().push(request(9, "on_top_of", "cube_9", "cube_1")));
  std::vector<MeasureReply> replies;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (replies.size() < 3 && std::chrono::steady_clock::now() < deadline) {
    MeasureReply m;
    if (loop.measure_replies().pop(m)) {
      replies.push_back(m);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  loop.stop();
  ASSERT_EQ(replies.size(), 3u);
  EXPECT_EQ(replies[0].tag, 7u);
  EXPECT_EQ(replies[1].tag, 8u);
  EXPECT_EQ(replies[2].tag, 9u);
  EXPECT_FALSE(replies[2].measured);  // cube_9 is not in the cell
  // The scene stood still: the same measures explain() takes now.
  for (int i = 0; i < 2; ++i) {
    const MeasureReply& m = replies[static_cast<std::size_t>(i)];
    ASSERT_TRUE(m.measured);
    const std::optional<Explanation> e =
        explain(cell.state(), "on_top_of", i == 0 ? "cube_2" : "cone_1", std::string_view("cube_1"));
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(m.measures.holds, e->holds);
    EXPECT_EQ(m.measures.mode, e->mode);
    EXPECT_EQ(to_text(m.measures.raw, m.measures.mode), e->text);
  }
  EXPECT_TRUE(replies[0].measures.holds);  // cube_2 rests on cube_1
  EXPECT_EQ(replies[0].measures.mode, SG_MODE_DESTROY);
  EXPECT_FALSE(replies[1].measures.holds);
  EXPECT_NE(to_text(replies[0].measures.raw, replies[0].measures.mode).find("gap 3 mm"), std::string::npos)
      << to_text(replies[0].measures.raw, replies[0].measures.mode);
}

}  // namespace
}  // namespace sg::service
