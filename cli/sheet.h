// A labelled contact sheet of images (the demo's overview of every style).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

#include "vk/target.h"

namespace restyle::cli {

// Tiles the images (each scaled to tile_width, keeping its aspect) in rows
// of columns, each with its label under it, on white; writes a PNG.
bool writeContactSheet(const std::vector<std::pair<std::string, vk::Pixels>>& images, uint32_t columns,
                       uint32_t tile_width, const std::string& path, std::string& error);

// Draws one line of text (stb_easy_font, scaled) in the grey level given,
// clipped to the image.
void drawText(vk::Pixels& image, int x, int y, const std::string& text, int scale, uint8_t grey);

// `restyle sheet -o OUT.png [--columns N] [--width W] IMAGE.png[=LABEL]...`:
// a contact sheet of PNG files (the label defaults to the file's name).
struct SheetOptions {
  std::string output;
  std::vector<std::string> images;
  uint32_t columns = 4, width = 320;
};
CLI::App* addSheetCommand(CLI::App& app, SheetOptions& options);
// Exit 0, 1 when the sheet cannot be written, 2 when an image cannot be read.
int runSheet(const SheetOptions& options);

}  // namespace restyle::cli
