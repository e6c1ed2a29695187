// The subcommands that draw with Vulkan: render, devices, styles.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scene/rsf_chunks.h"
#include "scene/stream.h"
#include "vk/renderer.h"

namespace restyle::cli {

struct RenderOptions {
  std::string input, output, style = "passthrough", size, device;
  uint64_t frame = 0;
  uint32_t msaa = 1;
  bool validate = false;
  double crease_degrees = 60.0;
  bool compare = false;  // --compare: measure against the frame's stored program image
  bool json = false;     // --json: the measures as one JSON object
  std::string program_image;  // --program-image: write the frame's stored program image as PNG
};

// What render and view start from: the capture's frames (frame < their
// count) and the image settings from --size and --msaa; extras (may be
// null) the frames' chunks. Returns 0, or the exit status after printing why.
int loadFrameAndSettings(const std::string& input, uint64_t frame, const std::string& size, uint32_t msaa,
                         std::vector<scene::Stream>& frames, vk::RenderSettings& settings,
                         std::vector<scene::FrameExtras>* extras = nullptr);

// Draws the frame and writes the PNG (-o); with --compare also measures it
// against the program's own image stored with the frame (capture
// --with-image) and prints PSNR, mean error and the share of pixels off by
// more than 8/255 (as JSON with --json).
int runRender(const RenderOptions& options);
int runDevices();
// Lists the built-in styles with their descriptions, or (path_of given)
// prints the file a style is loaded from.
int runStyles(const std::string& path_of);

}  // namespace restyle::cli
