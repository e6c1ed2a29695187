// The subcommands that draw with Vulkan: render, devices, styles.
#pragma once

#include <cstdint>
#include <string>

namespace restyle::cli {

struct RenderOptions {
  std::string input, output, style = "passthrough", size, device;
  uint64_t frame = 0;
  uint32_t msaa = 1;
  bool validate = false;
  double crease_degrees = 60.0;
};

// WxH, each 1..16384.
bool parseSize(const std::string& s, uint32_t& width, uint32_t& height);

int runRender(const RenderOptions& options);
int runDevices();
// Lists the built-in styles with their descriptions, or (path_of given)
// prints the file a style is loaded from.
int runStyles(const std::string& path_of);

}  // namespace restyle::cli
