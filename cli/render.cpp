// restyle render, devices, styles: drawing captured frames with a style on
// the Vulkan device, and listing what there is to draw with.
#include "cli/render.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "scene/image_error.h"
#include "scene/rsf.h"
#include "styles/style.h"
#include "vk/restyler.h"

namespace restyle::cli {

namespace fs = std::filesystem;

int loadFrameAndSettings(const std::string& input, uint64_t frame, const std::string& size, uint32_t msaa,
                         std::vector<scene::Stream>& frames, vk::RenderSettings& settings,
                         std::vector<scene::FrameExtras>* extras) {
  std::string error;
  if (!scene::loadCapture(input, frames, error, extras)) {
    std::fprintf(stderr, "restyle: %s\n", error.c_str());
    return 2;
  }
  if (frames.empty()) {
    std::fprintf(stderr, "restyle: %s holds no frames\n", input.c_str());
    return 2;
  }
  if (frame >= frames.size()) {
    std::fprintf(stderr, "restyle: --frame %llu: %s holds frames 0..%zu\n", static_cast<unsigned long long>(frame),
                 input.c_str(), frames.size() - 1);
    return 2;
  }
  if (!size.empty() && !vk::parseImageSize(size, settings.width, settings.height)) {
    std::fprintf(stderr, "restyle: --size %s: expected WxH, each 1..16384\n", size.c_str());
    return 2;
  }
  settings.msaa = msaa;
  return 0;
}

namespace {

// The program's image of frame o.frame for --compare and --program-image; 0, or the exit status after saying why.
int programImage(const RenderOptions& o, std::vector<scene::FrameExtras>& extras, scene::FrameImage& image) {
  image = std::move(extras[o.frame].image);
  if (image.empty()) {
    std::fprintf(stderr, "restyle: frame %llu of %s holds no program image (restyle capture --with-image)\n",
                 static_cast<unsigned long long>(o.frame), o.input.c_str());
    return 2;
  }
  return 0;
}

void printComparison(const RenderOptions& o, const std::string& style, const scene::FrameImage& image,
                     const scene::ImageError& e) {
  if (o.json) {
    // PSNR is null when the images are equal (infinite).
    const nlohmann::json psnr = std::isinf(e.psnr_db) ? nlohmann::json() : nlohmann::json(e.psnr_db);
    const nlohmann::json j = {{"file", o.input},         {"frame", o.frame},       {"style", style},
                              {"width", image.width},    {"height", image.height}, {"psnr_db", psnr},
                              {"mean_abs_error", e.mean_abs}, {"share_over_8", e.share_over_8}};
    std::printf("%s\n", j.dump().c_str());
    return;
  }
  std::printf("frame %llu, style %s, against the program's image (%ux%u): PSNR %.2f dB, mean error %.3f/255, "
              "%.3f%% of pixels off by more than 8/255\n",
              static_cast<unsigned long long>(o.frame), style.c_str(), image.width, image.height, e.psnr_db, e.mean_abs,
              100.0 * e.share_over_8);
}

}  // namespace

int runRender(const RenderOptions& o) {
  if (o.output.empty() && !o.compare && o.program_image.empty()) {
    std::fprintf(stderr, "restyle: render: -o OUT.png, --compare or --program-image is needed\n");
    return 2;
  }
  std::vector<scene::Stream> frames;
  std::vector<scene::FrameExtras> extras;
  vk::RenderSettings settings;
  if (const int rc = loadFrameAndSettings(o.input, o.frame, o.size, o.msaa, frames, settings, &extras)) return rc;
  scene::FrameImage image;
  if (o.compare || !o.program_image.empty()) {
    if (const int rc = programImage(o, extras, image)) return rc;
  }
  if (!o.program_image.empty()) {
    vk::Pixels own;
    own.width = image.width;
    own.height = image.height;
    own.rgba = image.rgba;
    std::string error;
    if (!vk::writePng(o.program_image, own, error)) {
      std::fprintf(stderr, "restyle: %s\n", error.c_str());
      return 1;
    }
    if (o.output.empty() && !o.compare) return 0;
  }
  if (o.compare) {
    if (!o.size.empty() && (settings.width != image.width || settings.height != image.height)) {
      std::fprintf(stderr, "restyle: --compare: --size %s differs from the program's image (%ux%u)\n", o.size.c_str(),
                   image.width, image.height);
      return 2;
    }
    settings.width = image.width;
    settings.height = image.height;
  }
  std::string error;
  vk::RestylerOptions ro;
  ro.device.device = o.device;
  ro.device.validate = o.validate;
  ro.crease_degrees = o.crease_degrees;
  auto restyler = vk::Restyler::create(ro);
  if (!restyler) {
    std::fprintf(stderr, "restyle: Vulkan: %s\n", restyler.error().str().c_str());
    return 1;
  }
  vk::Restyler& r = **restyler;
  if (!r.setStyle(o.style, error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }
  vk::Pixels pixels;
  vk::FrameTimes times;
  const scene::Stream& s = frames[o.frame];
  settings.frame = s.frame;
  auto st = r.render(s, settings, pixels, &times);
  if (!st) {
    std::fprintf(stderr, "restyle: render: %s\n", st.error().str().c_str());
    return 1;
  }
  if (!o.output.empty() && !vk::writePng(o.output, pixels, error)) {
    std::fprintf(stderr, "restyle: %s\n", error.c_str());
    return 1;
  }
  std::fprintf(stderr, "restyle: %s: %ux%u, style %s on %s, build %.2f ms, draw %.2f ms\n",
               o.output.empty() ? "(not written)" : o.output.c_str(), pixels.width, pixels.height,
               r.style()->name.c_str(), r.context().info().name.c_str(), times.build_ms, times.render.draw_ms);
  if (o.compare)
    printComparison(o, r.style()->name, image,
                    scene::imageError(pixels.rgba.data(), image.rgba.data(), size_t(image.width) * image.height));
  if (o.validate && r.context().validationMessages()) {
    std::fprintf(stderr, "restyle: %u validation messages\n", r.context().validationMessages());
    return 3;
  }
  return 0;
}

int runDevices() {
  auto list = vk::Context::listDevices();
  if (!list) {
    std::fprintf(stderr, "restyle: Vulkan: %s\n", list.error().str().c_str());
    return 1;
  }
  for (const auto& d : *list)
    std::printf("%u  %-40s %-10s Vulkan %u.%u%s%s\n", d.index, d.name.c_str(), d.type.c_str(),
                VK_API_VERSION_MAJOR(d.api_version), VK_API_VERSION_MINOR(d.api_version), d.usable ? "" : "  unusable: ",
                d.why_not.c_str());
  return 0;
}

int runStyles(const std::string& path_of) {
  if (!path_of.empty()) {
    const std::string p = styles::resolveStylePath(path_of);
    if (p.empty()) {
      std::fprintf(stderr, "restyle: no style '%s'\n", path_of.c_str());
      return 2;
    }
    std::printf("%s\n", fs::absolute(p).c_str());
    return 0;
  }
  int rc = 0;
  for (const auto& name : styles::builtinStyleNames()) {
    styles::Style s;
    styles::LoadError e;
    const std::string p = styles::resolveStylePath(name);
    if (p.empty() || !styles::loadStyle(p, {vk::builtinShaderDir()}, s, e)) {
      std::printf("%-20s (cannot load: %s)\n", name.c_str(), p.empty() ? "missing" : e.str().c_str());
      rc = 1;
      continue;
    }
    std::printf("%-20s %s\n", name.c_str(), s.description.c_str());
  }
  return rc;
}

}  // namespace restyle::cli
