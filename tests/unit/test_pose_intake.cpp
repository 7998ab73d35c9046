// sgd's pose intake (tools/sgd/pose_intake.hpp) without DDS: every class of
// bad input is refused and counted by its reason, nothing valid is lost with
// it, several sources are told apart, and objects leave.

#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

#include "cell_fixture.hpp"
#include "pose_intake.hpp"

namespace sg::service {
namespace {

using Clock = PoseIntake::Clock;

// A PoseArray_ sample as a DDS reader hands it over, with storage.
struct Msg {
  struct Obj {
    std::string id, type;
    std::array<double, 3> p{0.1, 0.0, 0.025};
    std::array<double, 4> q{0, 0, 0, 1};
    std::int8_t closed = -1;
  };
  std::string source = "camera";
  std::uint64_t seq = 1;
  std::int64_t stamp_ns = 1'000'000'000;
  std::vector<Obj> objects;
  std::vector<std::string> removed;

  std::vector<sg_msgs_msg_dds__ObjectPose_> poses;
  std::vector<char*> removed_ptrs;
  std::string frame_id = "world";
  sg_msgs_msg_dds__PoseArray_ sample{};

  const sg_msgs_msg_dds__PoseArray_& get() {
    poses.clear();
    for (Obj& o : objects) {
      sg_msgs_msg_dds__ObjectPose_ m{};
      m.id_ = o.id.data();
      m.type_ = o.type.data();
      m.pose_.position_ = {o.p[0], o.p[1], o.p[2]};
      m.pose_.orientation_ = {o.q[0], o.q[1], o.q[2], o.q[3]};
      m.closed_ = static_cast<std::uint8_t>(o.closed);
      poses.push_back(m);
    }
    removed_ptrs.clear();
    for (std::string& r : removed) removed_ptrs.push_back(r.data());
    sample.header_.stamp_.sec_ = static_cast<std::int32_t>(stamp_ns / 1'000'000'000);
    sample.header_.stamp_.nanosec_ = static_cast<std::uint32_t>(stamp_ns % 1'000'000'000);
    sample.header_.frame_id_ = frame_id.data();
    sample.source_ = source.data();
    sample.sequence_number_ = seq;
    sample.objects_ = {static_cast<uint32_t>(poses.size()), static_cast<uint32_t>(poses.size()), poses.data(), false};
    sample.removed_ = {static_cast<uint32_t>(removed_ptrs.size()), static_cast<uint32_t>(removed_ptrs.size()),
                       removed_ptrs.data(), false};
    return sample;
  }
};

class Intake : public ::testing::Test {
 protected:
  explicit Intake(const std::string& extra = "") {
    auto m = test::build_model(test::immediate_thesis_text() + extra);
    if (!m) throw std::runtime_error(m.error().message);
    model_ = std::make_unique<CellModel>(std::move(*m));
    mailbox_ = std::make_unique<rt::PoseMailbox>(model_->config().max_objects);
    intake_ = std::make_unique<PoseIntake>(*model_, *mailbox_, [this](const std::string& l) { log_.push_back(l); });
  }
  std::uint64_t refused(Refusal r) const { return intake_->refused()[static_cast<std::size_t>(r)]; }
  // The ids the next hand-over brings, and those it removes.
  std::pair<std::set<std::string>, std::set<std::string>> handed_over() {
    mailbox_->publish();
    PoseFrame f;
    std::set<std::string> ids, gone;
    if (!mailbox_->take(f)) return {};
    for (const PoseSample& s : f.samples) ids.emplace(s.id);
    for (const std::string_view r : f.removed) gone.emplace(r);
    return {ids, gone};
  }

  std::unique_ptr<CellModel> model_;
  std::unique_ptr<rt::PoseMailbox> mailbox_;
  std::unique_ptr<PoseIntake> intake_;
  std::vector<std::string> log_;
  Clock::time_point t0_ = Clock::now();
};

TEST_F(Intake, BadTextIsRefusedAndTheRestOfTheFrameTaken) {
  Msg m;
  m.objects = {{"cube_1", "cube"}, {"cube_\xff\xfe", "cube"}, {"cube\x01", "cube"}, {"cube_2", "cu\x80"}};
  intake_->take(m.get(), t0_);
  EXPECT_EQ(refused(refusal(SampleError::kBadText)), 3u);
  EXPECT_EQ(handed_over().first, std::set<std::string>{"cube_1"});
  ASSERT_FALSE(log_.empty());
  for (const std::string& line : log_) {
    EXPECT_TRUE(sg::printable_utf8(line)) << "a report must itself be printable: " << line;
  }
  EXPECT_NE(log_[0].find("\\xFF\\xFE"), std::string::npos) << log_[0];
}

TEST_F(Intake, AnOverLongIdCostsThatObjectAlone) {
  Msg m;
  m.objects = {{std::string(200, 'x'), "cube"}, {"cube_1", "cube"}};
  intake_->take(m.get(), t0_);
  EXPECT_EQ(refused(refusal(SampleError::kIdTooLong)), 1u);
  EXPECT_EQ(handed_over().first, std::set<std::string>{"cube_1"});
  ASSERT_EQ(log_.size(), 1u);
  EXPECT_LT(log_[0].size(), 400u) << "a 200-byte id is cut in the report";
}

TEST_F(Intake, EveryCopyOfAnIdGivenTwiceInOneFrameIsRefused) {
  Msg m;
  m.objects = {{"cube_1", "cube"}, {"cube_2", "cube"}, {"cube_1", "cube"}};
  m.objects[2].p = {0.5, 0, 0.025};
  intake_->take(m.get(), t0_);
  EXPECT_EQ(refused(refusal(SampleError::kDuplicateId)), 2u);
  EXPECT_EQ(handed_over().first, std::set<std::string>{"cube_2"});
}

TEST_F(Intake, AFrameWhoseStampGoesBackIsRefusedPerSource) {
  Msg a, b;
  a.objects = {{"cube_1", "cube"}};
  b.source = "robot";
  b.objects = {{"gripper_1", "gripper"}};
  a.stamp_ns = 2'000'000'000;
  intake_->take(a.get(), t0_);
  b.stamp_ns = 1'000'000'000;  // another source's clock: not "back"
  intake_->take(b.get(), t0_);
  a.seq = 2;
  a.stamp_ns = 1'500'000'000;  // back, for the same source
  intake_->take(a.get(), t0_);
  EXPECT_EQ(refused(Refusal::kStampBackwards), 1u);
  EXPECT_EQ(intake_->sources().at("camera").frames_refused, 1u);
  EXPECT_EQ(intake_->sources().at("robot").frames, 1u);
  // A source that starts its sequence numbers over starts its clock over.
  a.seq = 1;
  a.stamp_ns = 10;
  intake_->take(a.get(), t0_);
  EXPECT_EQ(refused(Refusal::kStampBackwards), 1u);
  EXPECT_EQ(intake_->sources().at("camera").restarts, 1u);
}

TEST_F(Intake, GapsInASourcesSequenceNumbersAreCountedLost) {
  Msg m;
  m.objects = {{"cube_1", "cube"}};
  for (const std::uint64_t seq : {1, 2, 5, 6, 10}) {
    m.seq = seq;
    m.stamp_ns += 1000;
    intake_->take(m.get(), t0_);
  }
  EXPECT_EQ(intake_->frames_lost(), 5u);
  EXPECT_EQ(intake_->sources().at("camera").frames_lost, 5u);
  EXPECT_EQ(intake_->frames_received(), 5u);
}

TEST_F(Intake, ABadSourceNameCostsTheFrame) {
  Msg m;
  m.source = "cam\nera";
  m.objects = {{"cube_1", "cube"}};
  intake_->take(m.get(), t0_);
  m.source = std::string(64, 's');
  intake_->take(m.get(), t0_);
  EXPECT_EQ(refused(Refusal::kBadSource), 2u);
  EXPECT_TRUE(intake_->sources().empty());
}

TEST_F(Intake, RemovedObjectsLeaveAndBadRemovalsAreCounted) {
  Msg m;
  m.objects = {{"cube_1", "cube"}, {"cube_2", "cube"}};
  intake_->take(m.get(), t0_);
  handed_over();
  m.seq = 2;
  m.objects = {};
  m.removed = {"cube_1", "\x01", ""};
  intake_->take(m.get(), t0_);
  EXPECT_EQ(refused(Refusal::kBadRemoval), 2u);
  EXPECT_EQ(intake_->objects_removed(), 1u);
  EXPECT_EQ(handed_over().second, std::set<std::string>{"cube_1"});
}

class IntakeThatRetires : public Intake {
 protected:
  IntakeThatRetires() : Intake("") {
    std::string text = test::immediate_thesis_text();
    text.replace(text.find("stale_after_ms"), 0, "retire_after_ms = 500.0\n");
    auto m = test::build_model(text);
    if (!m) throw std::runtime_error(m.error().message);
    model_ = std::make_unique<CellModel>(std::move(*m));
    intake_ = std::make_unique<PoseIntake>(*model_, *mailbox_, [this](const std::string& l) { log_.push_back(l); });
  }
};

// A sample of junk (many objects of a known type) fills the cell; retired
// after retire_after_ms unseen, it frees it for a real object.
TEST_F(IntakeThatRetires, JunkLeavesAfterRetireAfterMsAndARealObjectGetsIn) {
  Msg junk;
  junk.source = "junk";
  for (int i = 0; i < 10000; ++i) junk.objects.push_back({"junk_" + std::to_string(i), "cube"});
  intake_->take(junk.get(), t0_);
  const std::uint32_t capacity = model_->config().max_objects;
  EXPECT_EQ(refused(refusal(SampleError::kCapacityFull)), 10000u - capacity);
  handed_over();
  Msg real;
  real.objects = {{"cube_3", "cube"}};
  intake_->take(real.get(), t0_ + std::chrono::milliseconds(100));
  EXPECT_EQ(refused(refusal(SampleError::kCapacityFull)), 10000u - capacity + 1) << "the cell is full of junk";
  intake_->retire(t0_ + std::chrono::milliseconds(400));
  EXPECT_EQ(intake_->objects_retired(), 0u) << "not yet";
  intake_->retire(t0_ + std::chrono::milliseconds(600));
  EXPECT_EQ(intake_->objects_retired(), capacity);
  EXPECT_EQ(handed_over().second.size(), capacity);
  real.seq = 2;
  intake_->take(real.get(), t0_ + std::chrono::milliseconds(700));
  EXPECT_EQ(handed_over().first, std::set<std::string>{"cube_3"});
  EXPECT_TRUE(intake_->stale(t0_ + std::chrono::milliseconds(800)).empty());
}

TEST(CellConfigRetire, RetireAfterMsIsCheckedLikeStaleAfterMs) {
  std::string text = test::immediate_thesis_text();
  text.replace(text.find("stale_after_ms"), 0, "retire_after_ms = 5.0\n");
  const auto m = test::build_model(text);
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("cell.retire_after_ms"), std::string::npos) << m.error().message;
  std::string never = test::immediate_thesis_text();
  never.replace(never.find("stale_after_ms"), 0, "retire_after_ms = 0\n");
  const auto ok = test::build_model(never);
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->config().retire_after_s, 0.0);
}

}  // namespace
}  // namespace sg::service
