#include "intercept/present.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "intercept/log.h"
#include "scene/info.h"
#include "vk/restyler.h"

namespace restyle::intercept {

namespace {

struct Headless {
  std::unique_ptr<vk::Restyler> restyler;
  vk::RenderSettings settings;
  FILE* stats = nullptr;
  uint64_t seen = 0, written = 0;
  bool failed = false;
  vk::Pixels pixels;
};

Headless* g_headless = nullptr;

const char* env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

bool parseSize(const std::string& s, uint32_t& w, uint32_t& h) {
  unsigned a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%u%c%u%c", &a, &x, &b, &extra) != 3 || x != 'x' || !a || !b || a > 16384 || b > 16384)
    return false;
  w = a;
  h = b;
  return true;
}

void fail(Headless& h, const std::string& why) {
  log("headless: %s; passing the program's rendering through", why.c_str());
  h.failed = true;
  h.restyler.reset();
}

bool start(Headless& h, const PresentConfig& c) {
  if (!c.size.empty() && !parseSize(c.size, h.settings.width, h.settings.height)) {
    fail(h, "RESTYLE_SIZE=" + c.size + ": expected WxH");
    return false;
  }
  h.settings.msaa = c.msaa == 4 ? 4 : 1;
  std::error_code ec;
  std::filesystem::create_directories(c.out_dir, ec);
  if (ec) {
    fail(h, "cannot create " + c.out_dir + ": " + ec.message());
    return false;
  }
  vk::RestylerOptions ro;
  ro.device.device = c.device;
  ro.device.validate = c.validate;
  auto r = vk::Restyler::create(ro);
  if (!r) {
    fail(h, "Vulkan: " + r.error().str());
    return false;
  }
  h.restyler = std::move(*r);
  std::string error;
  if (!h.restyler->setStyle(c.style, error)) {
    // The error is "file:line: message" lines: print them as they are.
    log("%s", error.c_str());
    fail(h, "the style does not load");
    return false;
  }
  if (!c.stats.empty()) {
    h.stats = std::fopen(c.stats.c_str(), "we");
    if (!h.stats) log("headless: cannot write %s: %s", c.stats.c_str(), std::strerror(errno));
  }
  log("headless: style %s on %s, images in %s", h.restyler->style()->name.c_str(),
      h.restyler->context().info().name.c_str(), c.out_dir.c_str());
  return true;
}

}  // namespace

PresentConfig presentConfigFromEnv() {
  PresentConfig c;
  if (const char* v = env("RESTYLE_STYLE")) c.style = v;
  else c.style = "passthrough";
  c.out_dir = env("RESTYLE_OUT") ? env("RESTYLE_OUT") : "restyle-out";
  if (const char* v = env("RESTYLE_STATS")) c.stats = v;
  if (const char* v = env("RESTYLE_SIZE")) c.size = v;
  if (const char* v = env("RESTYLE_DEVICE")) c.device = v;
  if (const char* v = env("RESTYLE_MSAA")) c.msaa = uint32_t(std::strtoul(v, nullptr, 10));
  if (const char* v = env("RESTYLE_EVERY")) c.every = std::max<uint64_t>(1, std::strtoull(v, nullptr, 10));
  if (const char* v = env("RESTYLE_VALIDATE")) c.validate = std::strcmp(v, "1") == 0;
  return c;
}

uint64_t presentHeadless(const PresentConfig& c, const scene::Stream& stream) noexcept try {
  if (!g_headless) {
    g_headless = new Headless;  // kept for the process's life, as the layer's other state
    start(*g_headless, c);
  }
  Headless& h = *g_headless;
  if (h.failed) return h.written;
  if (h.seen++ % c.every != 0) return h.written;
  vk::FrameTimes times;
  h.settings.frame = stream.frame;
  const auto t0 = std::chrono::steady_clock::now();
  auto st = h.restyler->render(stream, h.settings, h.pixels, &times);
  if (!st) {
    fail(h, "render: " + st.error().str());
    return h.written;
  }
  char name[32];
  std::snprintf(name, sizeof name, "frame-%05llu.png", static_cast<unsigned long long>(h.written));
  std::string error;
  if (!vk::writePng((std::filesystem::path(c.out_dir) / name).string(), h.pixels, error)) {
    fail(h, error);
    return h.written;
  }
  h.written++;
  if (h.stats) {
    nlohmann::json j = scene::frameJson(stream, h.restyler->frame());
    j["image"] = name;
    j["style"] = h.restyler->style()->name;
    j["render_ms"] = {{"build", times.build_ms},
                      {"buffers", times.buffers_ms},
                      {"upload", times.render.upload_ms},
                      {"draw", times.render.draw_ms},
                      {"readback", times.render.readback_ms},
                      {"total", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count()}};
    j.erase("transforms");
    j.erase("batch_list");
    std::fprintf(h.stats, "%s\n", j.dump().c_str());
    std::fflush(h.stats);
  }
  if (c.validate && h.restyler->context().validationMessages())
    log("headless: %u Vulkan validation messages so far", h.restyler->context().validationMessages());
  return h.written;
} catch (...) {
  if (g_headless) fail(*g_headless, "internal error");
  return g_headless ? g_headless->written : 0;
}

}  // namespace restyle::intercept
