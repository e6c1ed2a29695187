// PNG output and input with stb_image_write and stb_image (Debian's libstb).
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBIW_WINDOWS_UTF8 0
#include <stb/stb_image_write.h>
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb/stb_image.h>

#include <cerrno>
#include <cstring>

#include "vk/restyler.h"

namespace restyle::vk {

bool writePng(const std::string& path, const Pixels& p, std::string& error) {
  if (p.width == 0 || p.height == 0 || p.rgba.size() != size_t(p.width) * p.height * 4) {
    error = "no image to write";
    return false;
  }
  if (!stbi_write_png(path.c_str(), int(p.width), int(p.height), 4, p.rgba.data(), int(p.width * 4))) {
    error = "cannot write " + path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

bool readPng(const std::string& path, Pixels& out, std::string& error) {
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 4);
  if (!data) {
    error = "cannot read " + path + ": " + stbi_failure_reason();
    return false;
  }
  out.width = uint32_t(w);
  out.height = uint32_t(h);
  out.rgba.assign(data, data + size_t(w) * h * 4);
  stbi_image_free(data);
  return true;
}

}  // namespace restyle::vk
