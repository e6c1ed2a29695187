// PNG output with stb_image_write (Debian's libstb).
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBIW_WINDOWS_UTF8 0
#include <stb/stb_image_write.h>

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

}  // namespace restyle::vk
