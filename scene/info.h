// A built frame described as JSON: the fields `restyle info --json` prints
// per frame (documented in `restyle info --help`) and the headless
// presenter's --stats lines carry. Counts that were not computed are null.
#pragma once

#include <nlohmann/json.hpp>

#include "scene/frame.h"

namespace restyle::scene {

nlohmann::json frameJson(const Stream& stream, const Frame& frame);

}  // namespace restyle::scene
