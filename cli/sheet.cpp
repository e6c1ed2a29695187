#include "cli/sheet.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include <stb/stb_easy_font.h>

#include "vk/restyler.h"

namespace restyle::cli {

namespace {

// Box-filtered resample of src to w x h.
void resample(const vk::Pixels& src, uint32_t w, uint32_t h, vk::Pixels& out) {
  out.width = w;
  out.height = h;
  out.rgba.assign(size_t(w) * h * 4, 255);
  for (uint32_t y = 0; y < h; ++y) {
    const uint32_t y0 = y * src.height / h, y1 = std::max(y0 + 1, (y + 1) * src.height / h);
    for (uint32_t x = 0; x < w; ++x) {
      const uint32_t x0 = x * src.width / w, x1 = std::max(x0 + 1, (x + 1) * src.width / w);
      uint32_t sum[4] = {0, 0, 0, 0}, n = 0;
      for (uint32_t sy = y0; sy < y1; ++sy)
        for (uint32_t sx = x0; sx < x1; ++sx, ++n)
          for (int c = 0; c < 4; ++c) sum[c] += src.rgba[(size_t(sy) * src.width + sx) * 4 + c];
      for (int c = 0; c < 4; ++c) out.rgba[(size_t(y) * w + x) * 4 + c] = uint8_t(sum[c] / std::max(1u, n));
    }
  }
}

}  // namespace

void drawText(vk::Pixels& img, int x, int y, const std::string& text, int scale, uint8_t grey) {
  static char buffer[270000];  // room for the quads of 400 characters
  const int quads = stb_easy_font_print(0, 0, const_cast<char*>(text.c_str()), nullptr, buffer, sizeof buffer);
  struct V {
    float x, y, z;
    unsigned char c[4];
  };
  const V* v = reinterpret_cast<const V*>(buffer);
  for (int q = 0; q < quads; ++q) {
    const V* p = v + 4 * q;
    const int qx0 = x + int(p[0].x) * scale, qy0 = y + int(p[0].y) * scale;
    const int qx1 = x + int(p[2].x) * scale, qy1 = y + int(p[2].y) * scale;
    for (int yy = std::max(0, qy0); yy < std::min(int(img.height), qy1); ++yy)
      for (int xx = std::max(0, qx0); xx < std::min(int(img.width), qx1); ++xx) {
        uint8_t* px = &img.rgba[(size_t(yy) * img.width + xx) * 4];
        px[0] = px[1] = px[2] = grey;
        px[3] = 255;
      }
  }
}

bool writeContactSheet(const std::vector<std::pair<std::string, vk::Pixels>>& images, uint32_t columns, uint32_t tile_width,
                       const std::string& path, std::string& error) {
  if (images.empty() || columns == 0) {
    error = "no images for the contact sheet";
    return false;
  }
  uint32_t tile_height = 0;
  for (const auto& [label, p] : images)
    if (p.width) tile_height = std::max(tile_height, tile_width * p.height / p.width);
  constexpr uint32_t kMargin = 12, kLabel = 30;
  const uint32_t rows = uint32_t((images.size() + columns - 1) / columns);
  vk::Pixels sheet;
  sheet.width = columns * (tile_width + kMargin) + kMargin;
  sheet.height = rows * (tile_height + kLabel + kMargin) + kMargin;
  sheet.rgba.assign(size_t(sheet.width) * sheet.height * 4, 255);
  vk::Pixels tile;
  for (size_t i = 0; i < images.size(); ++i) {
    const auto& [label, p] = images[i];
    const uint32_t cx = kMargin + uint32_t(i % columns) * (tile_width + kMargin);
    const uint32_t cy = kMargin + uint32_t(i / columns) * (tile_height + kLabel + kMargin);
    if (p.width && p.height) {
      resample(p, tile_width, tile_width * p.height / p.width, tile);
      for (uint32_t y = 0; y < tile.height; ++y)
        std::memcpy(&sheet.rgba[(size_t(cy + y) * sheet.width + cx) * 4], &tile.rgba[size_t(y) * tile.width * 4],
                    size_t(tile.width) * 4);
    }
    drawText(sheet, int(cx), int(cy + tile_height + 6), label, 2, 20);
  }
  return vk::writePng(path, sheet, error);
}

CLI::App* addSheetCommand(CLI::App& app, SheetOptions& o) {
  auto* cmd = app.add_subcommand("sheet", "Tile PNG images with labels into one contact sheet");
  cmd->add_option("-o,--output", o.output, "The PNG to write")->required();
  cmd->add_option("--columns", o.columns, "Images per row")->check(CLI::Range(1u, 64u));
  cmd->add_option("--width", o.width, "Width of each tile in pixels")->check(CLI::Range(16u, 4096u));
  cmd->add_option("images", o.images, "IMAGE.png or IMAGE.png=LABEL")->required();
  return cmd;
}

int runSheet(const SheetOptions& o) {
  std::vector<std::pair<std::string, vk::Pixels>> tiles;
  std::string error;
  for (const std::string& arg : o.images) {
    const size_t eq = arg.find('=');
    const std::string path = arg.substr(0, eq);
    std::string label = eq == std::string::npos ? path.substr(path.find_last_of('/') + 1) : arg.substr(eq + 1);
    vk::Pixels px;
    if (!vk::readPng(path, px, error)) {
      std::fprintf(stderr, "restyle: sheet: %s: %s\n", path.c_str(), error.c_str());
      return 2;
    }
    tiles.emplace_back(std::move(label), std::move(px));
  }
  if (!writeContactSheet(tiles, o.columns, o.width, o.output, error)) {
    std::fprintf(stderr, "restyle: sheet: %s\n", error.c_str());
    return 1;
  }
  return 0;
}

}  // namespace restyle::cli
