// Test access to the fake layer sink (fake_sink.cpp).
#pragma once

#include <vector>

#include "intercept/layer.h"

namespace restyle::intercept {
std::vector<scene::Stream>& fakeFrames();
Config& fakeConfig();
extern bool g_fake_recording;
}  // namespace restyle::intercept
