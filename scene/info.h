// A built frame described as JSON: the fields `restyle info --json` prints
// per frame (documented in `restyle info --help`) and the headless
// presenter's --stats lines carry. Counts that were not computed are null.
#pragma once

#include <nlohmann/json.hpp>

#include "scene/frame.h"

namespace restyle::scene {

// with_stream adds "transforms" and "batch_list" (the Stream itself, one
// entry per transform and batch); the presenter's per-frame lines leave
// them out rather than build them every frame.
nlohmann::json frameJson(const Stream& stream, const Frame& frame, bool with_stream = true);

}  // namespace restyle::scene
