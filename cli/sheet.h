// A labelled contact sheet of images (the demo's overview of every style).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "vk/target.h"

namespace restyle::cli {

// Tiles the images (each scaled to tile_width, keeping its aspect) in rows
// of columns, each with its label under it, on white; writes a PNG.
bool writeContactSheet(const std::vector<std::pair<std::string, vk::Pixels>>& images, uint32_t columns,
                       uint32_t tile_width, const std::string& path, std::string& error);

}  // namespace restyle::cli
