// What a cell refuses is decided once (sg/sample_check.hpp): the engine's
// ingest and io::CellInputCheck, which says it in words for sg eval and sgd,
// must refuse exactly the same samples, through arrivals, removals and a full
// cell, whatever comes.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "cell_fixture.hpp"
#include "sg/io/cell_input.hpp"
#include "sg/sample_check.hpp"

namespace sg::test {
namespace {

io::LogObject log_object(const Obj& o) {
  io::LogObject l;
  l.id = o.id;
  l.type = o.type;
  l.p = o.p;
  l.q = o.q;
  l.closed = o.closed;
  return l;
}

TEST(SampleCheck, TheEngineAndTheToolsRefuseTheSameSamples) {
  std::string text = immediate_thesis_text();
  text.replace(text.find("objects = 64"), 12, "objects = 4");
  Cell cell(text, true);
  io::CellInputCheck words(cell.model());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::string> ids = {"a", "b", "c", "d", "e", "f", ""};
  const std::vector<std::string> types = {"cube", "cone", "gripper", "cubee", ""};
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> pick_id(0, ids.size() - 1), pick_type(0, types.size() - 1);
  std::uniform_int_distribution<int> pick_fault(0, 9);
  std::size_t refused = 0, accepted = 0;
  for (int frame = 0; frame < 3000; ++frame) {
    Obj o = cube(ids[pick_id(rng)], 0.3 * (frame % 7), 0, 0.025);
    o.type = types[pick_type(rng)];
    switch (pick_fault(rng)) {
      case 0: o.p[1] = nan; break;
      case 1: o.q = {0, 0, 0, 0}; break;
      case 2: o.q = {0, 0, 0, 1.5}; break;
      case 3: o.q = {0, 0, std::numeric_limits<double>::infinity(), 1}; break;
      default: break;
    }
    // Now and then an object leaves, in a frame of its own (the engine
    // frees its slot from the next cycle on): both sides forget it.
    std::int64_t t_ns = frame * 20'000'000LL;
    if (frame % 11 == 10) {
      const std::string& id = ids[pick_id(rng)];
      words.left(id);
      cell.step({}, {id}, t_ns);
      t_ns += 10'000'000;
    }
    const std::string why = words.refusal(log_object(o));
    const StepResult r = cell.step({o}, t_ns);
    const bool engine_refused = r.stats.rejected_total() != 0;
    EXPECT_EQ(engine_refused, !why.empty())
        << "frame " << frame << ": '" << o.id << "' of type '" << o.type << "': tools say '" << why << "'";
    (why.empty() ? accepted : refused) += 1;
    if (HasFailure()) break;
  }
  // The draw reaches both sides and every kind of refusal.
  EXPECT_GT(accepted, 300u);
  EXPECT_GT(refused, 300u);
}

TEST(SampleCheck, EachRefusalHasItsReason) {
  Cell cell;
  const CellModel& m = cell.model();
  const PoseSample ok{"cube_1", "cube", {0, 0, 0}, {0, 0, 0, 1}, -1};
  EXPECT_EQ(check_sample(m, ok, "", false), SampleError::kOk);
  EXPECT_EQ(check_sample(m, ok, "cube", false), SampleError::kOk);
  EXPECT_EQ(check_sample(m, ok, "cone", false), SampleError::kTypeMismatch);
  EXPECT_EQ(check_sample(m, ok, "", true), SampleError::kCapacityFull);
  EXPECT_EQ(check_sample(m, ok, "cube", true), SampleError::kOk) << "a known object needs no new slot";
  PoseSample unknown = ok;
  unknown.type = "cubee";
  EXPECT_EQ(check_sample(m, unknown, "", false), SampleError::kUnknownType);
  EXPECT_EQ(check_sample(m, unknown, "cube", false), SampleError::kUnknownType);
  PoseSample bad = ok;
  bad.position[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(check_sample(m, bad, "cube", true), SampleError::kNonFinite) << "the pose first";
}

}  // namespace
}  // namespace sg::test
