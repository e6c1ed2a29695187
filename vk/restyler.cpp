#include "vk/restyler.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace restyle::vk {

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }
}  // namespace

std::string builtinShaderDir() {
  namespace fs = std::filesystem;
  if (const char* e = std::getenv("RESTYLE_SHADER_DIR"); e && *e) return e;
  std::error_code ec;
  if (fs::exists(fs::path(RESTYLE_SOURCE_DIR) / "shaders" / "restyle.glsl", ec))
    return (fs::path(RESTYLE_SOURCE_DIR) / "shaders").string();
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return (exe.parent_path().parent_path() / "share" / "restyle" / "shaders").string();
}

bool parseImageSize(const std::string& s, uint32_t& w, uint32_t& h) {
  unsigned a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%u%c%u%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X')) return false;
  if (a == 0 || b == 0 || a > 16384 || b > 16384) return false;
  w = a;
  h = b;
  return true;
}

Result<std::unique_ptr<Restyler>> Restyler::create(const RestylerOptions& options) {
  std::unique_ptr<Restyler> r(new Restyler());
  r->options_ = options;
  r->cache_ = scene::FrameCache(options.cache_bytes);
  r->buffers_.keep_geometry = options.resident_geometry;
  auto context = Context::create(options.device);
  if (!context) return context.error();
  r->context_ = std::move(*context);
  r->compiler_ = std::make_unique<ShaderCompiler>(options.spirv_cache);
  auto renderer = Renderer::create(*r->context_, *r->compiler_, {builtinShaderDir()});
  if (!renderer) return renderer.error();
  r->renderer_ = std::move(*renderer);
  return r;
}

bool Restyler::setStyle(const std::string& name_or_path, std::string& error) {
  const std::string path = styles::resolveStylePath(name_or_path);
  if (path.empty()) {
    error = "no style '" + name_or_path + "' (built-in styles: restyle styles; or give a .toml file)";
    return false;
  }
  styles::Style style;
  styles::LoadError le;
  if (!styles::loadStyle(path, {builtinShaderDir()}, style, le)) {
    error = le.str();
    return false;
  }
  return renderer_->setStyle(style, error);
}

void Restyler::resetCache() {
  cache_.clear();
  frame_.clear();
  buffers_ = scene::GpuBuffers{};
  buffers_.keep_geometry = options_.resident_geometry;
}

Status Restyler::render(const scene::Stream& stream, const RenderSettings& settings, Pixels& pixels, FrameTimes* times) {
  if (!renderer_->style()) return Error{VK_ERROR_INITIALIZATION_FAILED, "no style set"};
  const auto t0 = Clock::now();
  scene::BuildOptions bo;
  bo.needs = renderer_->style()->needs;
  bo.crease_degrees = options_.crease_degrees;
  bo.weld_tolerance = options_.weld_tolerance;
  scene::buildFrame(stream, bo, frame_, &cache_);
  const auto t1 = Clock::now();
  scene::buildGpuBuffers(stream, frame_, buffers_);
  if (times) {
    times->build_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    times->buffers_ms = msSince(t1);
  }
  return renderer_->render(stream, frame_, buffers_, settings, pixels, times ? &times->render : nullptr);
}

}  // namespace restyle::vk
