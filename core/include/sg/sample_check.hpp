// What a cell refuses of a pose sample, decided in one place: the engine's
// ingest (step()) and the tools that report refusals in words before they
// feed the engine (sg eval per log line, sgd per DDS sample;
// sg/io/cell_input.hpp) ask the same function. REAL-TIME safe.
#pragma once

#include <string_view>

#include "sg/cell_model.hpp"
#include "sg/pose.hpp"

namespace sg {

// The refusal of `sample` by a cell of `model`, or kOk. `known_type` is the
// type the cell holds the sample's id under now, empty for an id it does not
// hold; `cell_full` whether a new object would find no free slot. A
// duplicate id within one frame is the engine's own check (it sees cycles).
// For a new object it takes, the type's id goes to `new_type` (if given).
SampleError check_sample(const CellModel& model, const PoseSample& sample, std::string_view known_type,
                         bool cell_full, TypeId* new_type = nullptr) noexcept;

}  // namespace sg
