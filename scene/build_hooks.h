// Hooks into the Frame builder for its tests (internal to scene/ and
// tests/): turning its shortcuts off, and counting which paths it took.
#pragma once

#include <cstdint>

namespace restyle::scene {

// For tests: false sends every object through the cross-object eye-space
// weld (no isolated-object shortcut, no reuse of the previous frame), the
// reference the shortcuts must agree with exactly.
void setBuildShortcuts(bool enabled);
bool buildShortcuts();
// For tests: how often each path was taken on this thread.
struct BuildStats {
  uint64_t one_to_one_ranges = 0;  // ranges taken one to one
  uint64_t welded_ranges = 0;      // ranges welded in eye space
  uint64_t kept_frames = 0;        // builds that kept the whole frame
  uint64_t kept_topologies = 0;    // builds that kept the topology (only the view changed)
};
BuildStats& buildStats();

}  // namespace restyle::scene
