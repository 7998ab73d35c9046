// The thesis's states (tests/support/thesis_state_sets.hpp) with the
// acceptance harness that plays scenes through them (scenario_run.hpp).
#pragma once

#include "scenario_run.hpp"
