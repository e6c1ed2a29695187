#include "scene/rsf_image.h"

#include <cassert>
#include <cstring>

namespace restyle::scene {

namespace {
constexpr size_t kImageHeader = 12;  // width, height, format

void putU32(std::vector<uint8_t>& out, uint32_t v) {
  const auto* p = reinterpret_cast<const uint8_t*>(&v);
  out.insert(out.end(), p, p + 4);
}
}  // namespace

void writeImageChunk(const FrameImage& image, std::vector<uint8_t>& out) {
  assert(!image.empty() && image.rgba.size() == size_t(image.width) * image.height * 4);
  putU32(out, image.width);
  putU32(out, image.height);
  putU32(out, kImageFormatRgba8);
  out.insert(out.end(), image.rgba.begin(), image.rgba.end());
}

bool readImageChunk(const uint8_t* data, size_t size, FrameImage& image, std::string& why) {
  if (size < kImageHeader) {
    why = "image chunk shorter than its header";
    return false;
  }
  uint32_t w = 0, h = 0, format = 0;
  std::memcpy(&w, data, 4);
  std::memcpy(&h, data + 4, 4);
  std::memcpy(&format, data + 8, 4);
  if (w == 0 || h == 0 || w > kMaxFrameImageSide || h > kMaxFrameImageSide) {
    why = "image size " + std::to_string(w) + "x" + std::to_string(h) + " out of range";
    return false;
  }
  if (format != kImageFormatRgba8) {
    why = "unknown image format " + std::to_string(format);
    return false;
  }
  const size_t bytes = size_t(w) * h * 4;
  if (size - kImageHeader != bytes) {
    why = "image chunk of " + std::to_string(size) + " bytes for a " + std::to_string(w) + "x" + std::to_string(h) +
          " image";
    return false;
  }
  image.width = w;
  image.height = h;
  image.rgba.assign(data + kImageHeader, data + size);
  return true;
}

}  // namespace restyle::scene
