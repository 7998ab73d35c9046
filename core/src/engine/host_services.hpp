// The host services a plugin's evaluate may call (sg_host in plugin.h):
// surface distance and support contact from the geometry (FCL), relation
// counts from the triplet pool. REAL-TIME safe: each is a bounded read of
// the state they are bound to. (Relation ids are create's, from the model:
// sg_create_host, CellModel::build.)
#pragma once

#include "sg/plugin.h"

namespace sg::engine {

struct SceneData;

// The services bound to `state` (sg_host.ctx = &state), for every evaluate
// of that state's cycles and for tools that call a plugin themselves.
[[nodiscard]] sg_host host_services(SceneData& state) noexcept;

}  // namespace sg::engine
