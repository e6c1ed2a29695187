// The subcommands that draw with Vulkan: render, devices, styles.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scene/stream.h"
#include "vk/renderer.h"

namespace restyle::cli {

struct RenderOptions {
  std::string input, output, style = "passthrough", size, device;
  uint64_t frame = 0;
  uint32_t msaa = 1;
  bool validate = false;
  double crease_degrees = 60.0;
};

// What render and view start from: the capture's frames (frame < their
// count) and the image settings from --size and --msaa. Returns 0, or the
// exit status after printing why.
int loadFrameAndSettings(const std::string& input, uint64_t frame, const std::string& size, uint32_t msaa,
                         std::vector<scene::Stream>& frames, vk::RenderSettings& settings);

int runRender(const RenderOptions& options);
int runDevices();
// Lists the built-in styles with their descriptions, or (path_of given)
// prints the file a style is loaded from.
int runStyles(const std::string& path_of);

}  // namespace restyle::cli
