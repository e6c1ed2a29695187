// The whole restyling of one frame, as the CLI and the layer use it: Stream
// -> Frame (only what the style needs, with a cache across frames) -> GPU
// buffers -> the style's passes on the Vulkan device -> pixels.
#pragma once

#include <memory>
#include <string>

#include "scene/frame.h"
#include "scene/gpu.h"
#include "styles/style.h"
#include "vk/renderer.h"

namespace restyle::vk {

struct RestylerOptions {
  ContextOptions device;
  std::string spirv_cache = ShaderCompiler::defaultCacheDir();
  double crease_degrees = 60.0;
  double weld_tolerance = 1e-6;
  size_t cache_bytes = size_t(256) << 20;
  // Keep the geometry resident on the device while only the matrices
  // change (GpuBuffers::keep_geometry); false rebuilds and uploads it every
  // frame (for measuring).
  bool resident_geometry = true;
};

struct FrameTimes {
  double build_ms = 0, buffers_ms = 0;
  RenderStats render;
};

class Restyler {
 public:
  static Result<std::unique_ptr<Restyler>> create(const RestylerOptions& options);

  // Loads a style (built-in name or file) and makes it active; on failure
  // error holds "file:line: message" lines and the previous style stays.
  bool setStyle(const std::string& name_or_path, std::string& error);
  const styles::Style* style() const { return renderer_->style(); }
  Renderer& renderer() { return *renderer_; }
  Context& context() { return *context_; }
  // The compiler setStyle uses (thread-safe: a style watcher may warm its cache).
  ShaderCompiler& compiler() { return *compiler_; }

  // Rebuilds stream as a Frame with the style's needs and draws it.
  Status render(const scene::Stream& stream, const RenderSettings& settings, Pixels& pixels, FrameTimes* times = nullptr);
  const scene::Frame& frame() const { return frame_; }
  const scene::GpuBuffers& buffers() const { return buffers_; }
  // Forgets every cached mesh, the last frame and its GPU buffers: the next
  // render builds and uploads everything from scratch (tests compare the
  // two paths).
  void resetCache();

 private:
  Restyler() = default;
  RestylerOptions options_;
  std::unique_ptr<Context> context_;
  std::unique_ptr<ShaderCompiler> compiler_;
  std::unique_ptr<Renderer> renderer_;
  scene::FrameCache cache_;
  scene::Frame frame_;
  scene::GpuBuffers buffers_;
};

// Where the built-in shaders are: $RESTYLE_SHADER_DIR, else the source
// tree's shaders/, else <exe>/../share/restyle/shaders.
std::string builtinShaderDir();

// Parses an image size "WxH" (or "WXH"), each 1..16384.
bool parseImageSize(const std::string& text, uint32_t& width, uint32_t& height);

// Writes pixels as a PNG; false with a reason on failure.
bool writePng(const std::string& path, const Pixels& pixels, std::string& error);
// Reads a PNG as RGBA8; false with a reason on failure.
bool readPng(const std::string& path, Pixels& pixels, std::string& error);

}  // namespace restyle::vk
