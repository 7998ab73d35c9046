// Acceptance (docs/SEMANTICS.md "Acceptance"): the thesis's two tests, end to end as a user runs
// them — sg-sim plays the scenario into a pose log, sg eval evaluates it, and
// the graph passes, in order, through each operation's state exactly.

#include "thesis_states.hpp"

namespace sg::test {
namespace {

TEST(Thesis, Test1Stacking) { expect_passes_through(play("thesis_test1_stacking.toml"), kTest1); }

TEST(Thesis, Test2UnstackAndTilt) { expect_passes_through(play("thesis_test2_unstack_tilt.toml"), kTest2); }

// The same scenes under pose noise (σ 1 mm, 0.5°): the states still come, in
// order, and no state flickers back.
TEST(Thesis, Test1StackingUnderNoise) {
  expect_passes_through(play("thesis_test1_stacking.toml", "--noise-pos 0.001 --noise-rot 0.0087 --seed 11"), kTest1);
}

TEST(Thesis, Test2UnstackAndTiltUnderNoise) {
  expect_passes_through(play("thesis_test2_unstack_tilt.toml", "--noise-pos 0.001 --noise-rot 0.0087 --seed 12"),
                        kTest2);
}

}  // namespace
}  // namespace sg::test
