// Draws a Frame with the passes of a Style into an offscreen Target.
//
// Every pass reads the Frame's buffers (shaders/frame_layout.h) from one
// descriptor set (shaders/restyle.glsl declares it), the style's params from
// a uniform block and its textures from a second set. Vertices are pulled by
// index in the shaders (no vertex input state); per-batch projection,
// viewport and depth range are applied in the vertex shader, so HUDs,
// weapons and skies drawn with their own projection stay where the program
// put them. The GL -> Vulkan vertical flip is done once, by a negative
// viewport height. The geometry (object space) stays resident in a
// host-visible buffer while GpuBuffers::geometry_version stays, the edge
// flags and lists while they do not change; the per-frame view (matrices,
// states, globals, params) goes through a ring of host-visible buffers.
// Every buffer only grows (no allocation per frame in the steady state).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vk/program_textures.h"

#include "scene/frame.h"
#include "scene/gpu.h"
#include "styles/style.h"
#include "vk/compiler.h"
#include "vk/context.h"
#include "vk/target.h"

namespace restyle::vk {

struct RenderSettings {
  uint32_t width = 0, height = 0;  // 0: the program's window size (from the viewports)
  uint32_t msaa = 1;               // 1 or 4
  double time = 0;                 // seconds, for styles that animate
  uint64_t frame = 0;
};

struct RenderStats {
  double upload_ms = 0, draw_ms = 0, readback_ms = 0;
  uint64_t edges_drawn = 0;  // edges sent to the edge passes, all passes together
  bool ring_grew = false;    // this frame's ring slot (or a resident buffer) had to be reallocated
  // Bytes written for the device this frame: the geometry only when it
  // changed (GpuBuffers::geometry_version), the edge flags and lists only
  // when they differ from the last frame's, the matrices, states, globals
  // and params always.
  uint64_t bytes_uploaded = 0;
  uint64_t buffers_reused = 0;  // resident sections left as they were (5 geometry, 2 edge view)
  ProgramTextureStats textures;  // the program's textures the frame sampled
};

class Renderer {
 public:
  // shader_dirs: where #include "restyle.glsl" and the built-in shaders are
  // found (shaders/). compiler must outlive the renderer.
  static Result<std::unique_ptr<Renderer>> create(Context& context, ShaderCompiler& compiler,
                                                  std::vector<std::string> shader_dirs);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Compiles the style's shaders, builds its pipelines and textures. On any
  // failure returns false with "file:line: message" lines (or a Vulkan
  // error) in error, and the previous style stays active.
  bool setStyle(const styles::Style& style, std::string& error);
  const styles::Style* style() const;
  // Sets a param of the active style (clamped to its range); false when the
  // style has no such param.
  bool setParam(const std::string& name, const std::array<float, 4>& value);
  // The current values of the active style's params, in Style::params order.
  std::vector<std::array<float, 4>> paramValues() const;

  // Draws one frame and reads it back into pixels.
  Status render(const scene::Stream& stream, const scene::Frame& frame, const scene::GpuBuffers& buffers,
                const RenderSettings& settings, Pixels& pixels, RenderStats* stats = nullptr);

  // The program's window size implied by a stream's viewports.
  static std::array<uint32_t, 2> windowSize(const scene::Stream& stream);

 private:
  struct Impl;
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace restyle::vk
