// The program's own image of a captured frame in a .rsf file (`restyle
// capture --with-image`): its pixels as the layer read them at the frame's
// end, stored in the frame's "IMAG" chunk (rsf_chunks.h) so that a style can
// be measured against what the program drew (`restyle render --compare`).
//
// Chunk payload (little-endian): u32 width, u32 height, u32 format (1: RGBA8,
// top row first), then width * height * 4 bytes. Width and height are
// 1..kMaxFrameImageSide; the payload size must be exactly that.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace restyle::scene {

struct FrameImage {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4 bytes, top row first (as PNG and vk::Pixels)
  bool empty() const { return width == 0 || height == 0; }
};

constexpr uint32_t kImageChunkTag = 0x47414D49;  // "IMAG"
constexpr uint32_t kImageFormatRgba8 = 1;
constexpr uint32_t kMaxFrameImageSide = 16384;

// Appends the chunk payload of a non-empty image (rgba.size() must be
// width * height * 4) to out.
void writeImageChunk(const FrameImage& image, std::vector<uint8_t>& out);

// Parses a chunk payload of size bytes at data into image; false with a
// one-line reason in why when the sizes, the format or the byte count are
// wrong (nothing is allocated before the byte count is checked).
bool readImageChunk(const uint8_t* data, size_t size, FrameImage& image, std::string& why);

}  // namespace restyle::scene
