#include "vk/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "vk/pipeline.h"

namespace restyle::vk {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// Set 0 bindings (shaders/restyle.glsl).
enum Binding : uint32_t {
  kGlobals = 0, kParams, kVertices, kBatches, kStates, kEdges, kEdgeList, kEdgeFlags, kBindingCount,
};

// Index and storage sections, several to a host-visible buffer.
struct Section {
  VkDeviceSize offset = 0, size = 0;
};

// Lays sections out one after the other at the device's alignment.
struct Layout {
  VkDeviceSize align = 16, cursor = 0;
  Section place(VkDeviceSize bytes) {
    Section s{cursor, std::max<VkDeviceSize>(bytes, 16)};
    cursor = (cursor + s.size + align - 1) / align * align;
    return s;
  }
};

// A buffer whose contents stay from frame to frame, rewritten only when
// they change: render() waits for its frame before it returns, so no frame
// in flight reads it then.
struct Resident {
  Buffer buffer;
  uint64_t version = 0;  // what it holds (0: nothing)
};

struct Slot {
  Buffer buffer;
  VkFence fence = VK_NULL_HANDLE;
  VkCommandBuffer cb = VK_NULL_HANDLE;
  VkDescriptorSet set = VK_NULL_HANDLE;
};

// Begins rendering into `color` over a cleared depth attachment, with the
// viewport and scissor on the whole target. GL's window y runs up, Vulkan's
// down: one flip, here (for the image and the G-buffer alike).
void beginRendering(Context& c, VkCommandBuffer cb, const VkRenderingAttachmentInfo& color, VkImageView depth,
                    uint32_t width, uint32_t height) {
  VkRenderingAttachmentInfo da{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  da.imageView = depth;
  da.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
  da.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  da.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  da.clearValue.depthStencil = {1.0f, 0};
  VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
  ri.renderArea = {{0, 0}, {width, height}};
  ri.layerCount = 1;
  ri.colorAttachmentCount = 1;
  ri.pColorAttachments = &color;
  ri.pDepthAttachment = &da;
  c.cmdBeginRendering(cb, &ri);
  const VkViewport viewport{0, float(height), float(width), -float(height), 0, 1};
  const VkRect2D scissor{{0, 0}, {width, height}};
  vkCmdSetViewport(cb, 0, 1, &viewport);
  vkCmdSetScissor(cb, 0, 1, &scissor);
}

}  // namespace

struct Renderer::Impl {
  Context& c;
  ShaderCompiler& compiler;
  std::vector<std::string> dirs;
  VkDescriptorSetLayout frame_layout = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  std::array<Slot, 2> slots;
  uint32_t next_slot = 0;
  std::unique_ptr<StyleObjects> style;
  std::unique_ptr<ProgramTextures> program_textures;  // set 3
  std::vector<scene::ProgramRun> triangle_runs, point_runs;  // this frame's, for program_textures passes
  uint64_t frames = 0;
  std::unique_ptr<Target> target;
  Image gbuffer_color, gbuffer_depth;  // for styles with target = "gbuffer" passes; sized as the target
  std::vector<uint32_t> edge_lists;     // scratch, reused
  std::vector<uint32_t> edge_list_at;   // per pass: offset, count pairs
  // The geometry (vertices, edges, triangles, lines, points), resident
  // while GpuBuffers::geometry_version stays; the edge flags and lists,
  // resident while they do not change (last_flags / last_lists: what the
  // buffer holds).
  Resident geometry, edge_view;
  Section g_vertices, g_edges, g_triangles, g_lines, g_points, v_flags, v_lists;
  std::vector<uint8_t> last_flags;
  std::vector<uint32_t> last_lists;

  Impl(Context& context, ShaderCompiler& comp) : c(context), compiler(comp) {}
  ~Impl() {
    VkDevice d = c.device();
    vkDeviceWaitIdle(d);
    style.reset();
    target.reset();
    gbuffer_color.reset();
    gbuffer_depth.reset();
    for (Slot& s : slots) {
      if (s.fence) vkDestroyFence(d, s.fence, nullptr);
      if (s.cb) vkFreeCommandBuffers(d, c.commandPool(), 1, &s.cb);
      s.buffer.reset();
    }
    geometry.buffer.reset();
    edge_view.buffer.reset();
    program_textures.reset();
    if (pool) vkDestroyDescriptorPool(d, pool, nullptr);
    if (frame_layout) vkDestroyDescriptorSetLayout(d, frame_layout, nullptr);
  }

  Status init() {
    std::array<VkDescriptorSetLayoutBinding, kBindingCount> b{};
    for (uint32_t i = 0; i < kBindingCount; ++i) {
      b[i].binding = i;
      b[i].descriptorCount = 1;
      b[i].descriptorType = i <= kParams ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      b[i].stageFlags = VK_SHADER_STAGE_ALL_GRAPHICS;
    }
    VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    li.bindingCount = kBindingCount;
    li.pBindings = b.data();
    RS_VK_TRY(vkCreateDescriptorSetLayout(c.device(), &li, nullptr, &frame_layout));
    const VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 2 * uint32_t(slots.size())},
                                           {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 6 * uint32_t(slots.size())}};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = uint32_t(slots.size());
    pi.poolSizeCount = 2;
    pi.pPoolSizes = sizes;
    RS_VK_TRY(vkCreateDescriptorPool(c.device(), &pi, nullptr, &pool));
    auto pt = ProgramTextures::create(c);
    if (!pt) return pt.error();
    program_textures = std::move(*pt);
    for (Slot& s : slots) {
      VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
      ai.descriptorPool = pool;
      ai.descriptorSetCount = 1;
      ai.pSetLayouts = &frame_layout;
      RS_VK_TRY(vkAllocateDescriptorSets(c.device(), &ai, &s.set));
      VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
      fi.flags = VK_FENCE_CREATE_SIGNALED_BIT;
      RS_VK_TRY(vkCreateFence(c.device(), &fi, nullptr, &s.fence));
      VkCommandBufferAllocateInfo ci{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
      ci.commandPool = c.commandPool();
      ci.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
      ci.commandBufferCount = 1;
      RS_VK_TRY(vkAllocateCommandBuffers(c.device(), &ci, &s.cb));
    }
    return Ok{};
  }

  // For styles with a pass that follows the program: the frame's runs
  // (scene::ProgramRun) and its textures resident; nothing uploaded for
  // the others.
  Status followProgram(const scene::Stream& stream, const scene::GpuBuffers& g, ProgramTextureStats& stats) {
    bool follows = false;
    for (const styles::Pass& pass : style->style.passes) follows = follows || pass.program_textures;
    triangle_runs.clear();
    point_runs.clear();
    if (follows) {
      scene::programRuns(g.triangles, 3, stream, g, triangle_runs);
      scene::programRuns(g.points, 1, stream, g, point_runs);
    }
    static const std::vector<scene::ProgramTexture> kNone;
    return program_textures->update(follows ? stream.textures : kNone, ++frames, stats);
  }

  // Pass p (program_textures) as the program drew it: a draw per run of one
  // texture and state, in its order, with that texture's set, the pipeline
  // of its blending, its depth test and writes, and the depth buffer
  // cleared where the program cleared its own.
  void drawProgramRuns(VkCommandBuffer cb, const styles::Pass& pass, size_t p, VkPipeline bound, VkBuffer geometry,
                       VkDeviceSize index_offset, PassPush& push, uint32_t width, uint32_t height) {
    const std::array<VkPipeline, 4>& follow = style->program_pipelines[p];
    const bool triangles = pass.source == styles::Source::Triangles;
    vkCmdBindIndexBuffer(cb, geometry, index_offset, VK_INDEX_TYPE_UINT32);
    uint32_t layer = 0;
    for (const scene::ProgramRun& run : triangles ? triangle_runs : point_runs) {
      if (run.layer != layer && triangles) {
        const VkClearAttachment clear{VK_IMAGE_ASPECT_DEPTH_BIT, 0, {.depthStencil = {1.0f, 0}}};
        const VkClearRect rect{{{0, 0}, {width, height}}, 0, 1};
        vkCmdClearAttachments(cb, 1, &clear, 1, &rect);
        layer = run.layer;
      }
      if (VkPipeline want = follow[(run.state >> 1) & 3u]; want != bound) {
        vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, want);
        bound = want;
      }
      vkCmdSetDepthTestEnable(cb, pass.depth_test && (run.state & 8u) ? VK_TRUE : VK_FALSE);
      vkCmdSetDepthWriteEnable(cb, pass.depth_write && (run.state & 1u) ? VK_TRUE : VK_FALSE);
      const VkDescriptorSet texture = program_textures->set(run.slot);
      vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, style->layout, 3, 1, &texture, 0, nullptr);
      push.texture_slot = run.slot;
      vkCmdPushConstants(cb, style->layout, VK_SHADER_STAGE_ALL_GRAPHICS, 0, sizeof push, &push);
      vkCmdDrawIndexed(cb, run.count, pass.repeat, run.first, 0, 0);
    }
  }

  // The G-buffer images at the target's size when the style draws into
  // one, and the style's set 2 pointed at them.
  Status ensureGBuffer(uint32_t width, uint32_t height) {
    if (!style->style.usesGBuffer()) return Ok{};
    if (!gbuffer_color.handle() || gbuffer_color.desc().width != width || gbuffer_color.desc().height != height) {
      vkDeviceWaitIdle(c.device());
      ImageDesc cd;
      cd.width = width;
      cd.height = height;
      cd.format = kGBufferFormat;
      cd.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
      auto color = Image::create(c, cd);
      if (!color) return color.error();
      ImageDesc dd = cd;
      dd.format = Target::kDepthFormat;
      dd.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
      auto depth = Image::create(c, dd);
      if (!depth) return depth.error();
      gbuffer_color = std::move(*color);
      gbuffer_depth = std::move(*depth);
    }
    // A new image was waited for above, and a new style's set is unused.
    writeGBufferDescriptor(*style, gbuffer_color.view());
    return Ok{};
  }

  // Records the style's target = "gbuffer" passes into the G-buffer (cleared
  // to w = 0, "no surface") and leaves it ready to be sampled.
  template <class DrawPass>
  void recordGBuffer(VkCommandBuffer cb, uint32_t width, uint32_t height, DrawPass&& draw_pass) {
    transition(cb, gbuffer_color, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    transition(cb, gbuffer_depth, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL);
    VkRenderingAttachmentInfo ca{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    ca.imageView = gbuffer_color.view();
    ca.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    ca.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    ca.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    ca.clearValue.color = {{0, 0, 0, 0}};
    beginRendering(c, cb, ca, gbuffer_depth.view(), width, height);
    for (size_t p = 0; p < style->style.passes.size(); ++p)
      if (style->style.passes[p].target_gbuffer) draw_pass(p);
    c.cmdEndRendering(cb);
    transition(cb, gbuffer_color, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  }

  // Makes r's buffer hold at least bytes; a new buffer holds nothing.
  Status reserve(Resident& r, VkDeviceSize bytes, RenderStats* stats) {
    if (r.buffer.handle() && r.buffer.size() >= bytes) return Ok{};
    // With headroom, so a slowly growing scene does not reallocate every frame.
    auto b = Buffer::create(c, bytes + bytes / 2,
                            VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT, true);
    if (!b) return b.error();
    r.buffer = std::move(*b);
    r.version = 0;
    if (stats) stats->ring_grew = true;
    return Ok{};
  }

  // Which edges each edge pass draws, into one list.
  void buildEdgeLists(const scene::GpuBuffers& g) {
    edge_lists.clear();
    edge_list_at.assign(2 * style->style.passes.size(), 0);
    for (size_t p = 0; p < style->style.passes.size(); ++p) {
      const styles::Pass& pass = style->style.passes[p];
      if (pass.source != styles::Source::Edges) continue;
      edge_list_at[2 * p] = uint32_t(edge_lists.size());
      const uint32_t filter = pass.classify_gpu ? pass.edge_filter & ~uint32_t(RS_EDGE_SILHOUETTE) : pass.edge_filter;
      const bool gpu_silhouettes = pass.classify_gpu && (pass.edge_filter & RS_EDGE_SILHOUETTE);
      for (uint32_t e = 0; e < g.edge_flags.size(); ++e) {
        const uint32_t flags = g.edge_flags[e];
        if (pass.all_edges || (flags & filter) || (gpu_silhouettes && (flags & RS_EDGE_TWO_FACES)))
          edge_lists.push_back(e);
      }
      edge_list_at[2 * p + 1] = uint32_t(edge_lists.size()) - edge_list_at[2 * p];
    }
  }
};

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::~Renderer() = default;

Result<std::unique_ptr<Renderer>> Renderer::create(Context& context, ShaderCompiler& compiler,
                                                   std::vector<std::string> shader_dirs) {
  auto impl = std::make_unique<Impl>(context, compiler);
  impl->dirs = std::move(shader_dirs);
  auto s = impl->init();
  if (!s) return s.error();
  return std::unique_ptr<Renderer>(new Renderer(std::move(impl)));
}

bool Renderer::setStyle(const styles::Style& style, std::string& error) {
  const VkSampleCountFlagBits samples = impl_->style ? impl_->style->samples : VK_SAMPLE_COUNT_1_BIT;
  auto so = buildStyleObjects(impl_->c, impl_->compiler, impl_->dirs, impl_->frame_layout,
                              impl_->program_textures->layout(), style, samples);
  if (!so) {
    error = so.error().result == VK_ERROR_INITIALIZATION_FAILED ? so.error().reason : so.error().str();
    return false;
  }
  vkDeviceWaitIdle(impl_->c.device());
  impl_->style = std::move(*so);
  return true;
}

const styles::Style* Renderer::style() const { return impl_->style ? &impl_->style->style : nullptr; }

bool Renderer::setParam(const std::string& name, const std::array<float, 4>& value) {
  if (!impl_->style) return false;
  const auto& params = impl_->style->style.params;
  for (size_t i = 0; i < params.size(); ++i) {
    if (params[i].name != name) continue;
    auto v = value;
    for (int k = 0; k < 4; ++k) {
      if (params[i].has_min) v[k] = std::max(v[k], params[i].min[k]);
      if (params[i].has_max) v[k] = std::min(v[k], params[i].max[k]);
    }
    impl_->style->params[i] = v;
    return true;
  }
  return false;
}

std::vector<std::array<float, 4>> Renderer::paramValues() const {
  return impl_->style ? impl_->style->params : std::vector<std::array<float, 4>>{};
}

std::array<uint32_t, 2> Renderer::windowSize(const scene::Stream& s) {
  int32_t w = 0, h = 0;
  for (const auto& t : s.transforms) {
    w = std::max(w, t.viewport[0] + t.viewport[2]);
    h = std::max(h, t.viewport[1] + t.viewport[3]);
  }
  if (w <= 0 || h <= 0) return {640, 480};
  return {uint32_t(std::min(w, 16384)), uint32_t(std::min(h, 16384))};
}

Status Renderer::render(const scene::Stream& stream, const scene::Frame& frame, const scene::GpuBuffers& g,
                        const RenderSettings& settings, Pixels& pixels, RenderStats* stats) {
  Impl& m = *impl_;
  if (stats) *stats = RenderStats{};
  if (!m.style) return Error{VK_ERROR_INITIALIZATION_FAILED, "no style set"};
  VkDevice d = m.c.device();
  const auto window = windowSize(stream);
  const uint32_t width = settings.width ? settings.width : window[0];
  const uint32_t height = settings.height ? settings.height : window[1];
  const VkSampleCountFlagBits samples = settings.msaa == 4 ? VK_SAMPLE_COUNT_4_BIT : VK_SAMPLE_COUNT_1_BIT;
  if (settings.msaa != 1 && settings.msaa != 4) return Error{VK_ERROR_FORMAT_NOT_SUPPORTED, "MSAA must be 1 or 4"};
  if (m.style->samples != samples) {
    auto so = buildStyleObjects(m.c, m.compiler, m.dirs, m.frame_layout, m.program_textures->layout(),
                                m.style->style, samples);
    if (!so) return so.error();
    vkDeviceWaitIdle(d);
    (*so)->params = m.style->params;
    m.style = std::move(*so);
  }
  if (!m.target || m.target->width() != width || m.target->height() != height || m.target->msaa() != settings.msaa) {
    vkDeviceWaitIdle(d);
    auto t = Target::create(m.c, width, height, settings.msaa);
    if (!t) return t.error();
    m.target = std::make_unique<Target>(std::move(*t));
  }
  if (auto gs = m.ensureGBuffer(width, height); !gs) return gs.error();
  const auto t_upload = Clock::now();
  Slot& slot = m.slots[m.next_slot];
  m.next_slot = (m.next_slot + 1) % m.slots.size();
  RS_VK_TRY(vkWaitForFences(d, 1, &slot.fence, VK_TRUE, UINT64_MAX));
  ProgramTextureStats texture_stats;
  if (auto t = m.followProgram(stream, g, texture_stats); !t) return t.error();
  const VkDescriptorSet white_set = m.program_textures->set(0);
  m.buildEdgeLists(g);

  // The device's alignment for every section.
  const auto& limits = m.c.properties().limits;
  const VkDeviceSize align = std::max<VkDeviceSize>(
      {16, limits.minStorageBufferOffsetAlignment, limits.minUniformBufferOffsetAlignment});
  uint64_t uploaded = 0, reused = 0;

  // The geometry: uploaded when it changed (or its buffer had to grow),
  // else it stays as it is.
  if (m.geometry.version != g.geometry_version || !m.geometry.buffer.handle()) {
    Layout lay{align};
    m.g_vertices = lay.place(g.vertices.size() * sizeof(gpu::RsVertex));
    m.g_edges = lay.place(g.edges.size() * sizeof(gpu::RsEdge));
    m.g_triangles = lay.place(g.triangles.size() * 4);
    m.g_lines = lay.place(g.lines.size() * 4);
    m.g_points = lay.place(g.points.size() * 4);
    if (auto r = m.reserve(m.geometry, lay.cursor, stats); !r) return r.error();
    uint8_t* base = static_cast<uint8_t*>(m.geometry.buffer.mapped());
    auto put = [&](const Section& sec, const void* data, size_t bytes) {
      if (bytes) std::memcpy(base + sec.offset, data, bytes);
      uploaded += bytes;
    };
    put(m.g_vertices, g.vertices.data(), g.vertices.size() * sizeof(gpu::RsVertex));
    put(m.g_edges, g.edges.data(), g.edges.size() * sizeof(gpu::RsEdge));
    put(m.g_triangles, g.triangles.data(), g.triangles.size() * 4);
    put(m.g_lines, g.lines.data(), g.lines.size() * 4);
    put(m.g_points, g.points.data(), g.points.size() * 4);
    m.geometry.version = g.geometry_version;
  } else {
    reused += 5;
  }

  // The edge flags and lists: they change with the view (silhouettes) but
  // mostly stay; uploaded when they differ from what the buffer holds.
  if (!m.edge_view.buffer.handle() || m.edge_view.version == 0 || m.last_flags != g.edge_flags ||
      m.last_lists != m.edge_lists) {
    Layout lay{align};
    m.v_flags = lay.place((g.edge_flags.size() + 3) / 4 * 4);
    m.v_lists = lay.place(m.edge_lists.size() * 4);
    if (auto r = m.reserve(m.edge_view, lay.cursor, stats); !r) return r.error();
    uint8_t* base = static_cast<uint8_t*>(m.edge_view.buffer.mapped());
    if (!g.edge_flags.empty()) std::memcpy(base + m.v_flags.offset, g.edge_flags.data(), g.edge_flags.size());
    if (!m.edge_lists.empty()) std::memcpy(base + m.v_lists.offset, m.edge_lists.data(), m.edge_lists.size() * 4);
    uploaded += g.edge_flags.size() + m.edge_lists.size() * 4;
    // assign() keeps the vectors' memory once they are large enough.
    m.last_flags.assign(g.edge_flags.begin(), g.edge_flags.end());
    m.last_lists.assign(m.edge_lists.begin(), m.edge_lists.end());
    m.edge_view.version = 1;
  } else {
    reused += 2;
  }

  // The view of this frame, into the slot: globals, params, matrices, states.
  Layout lay{align};
  const size_t param_slots = std::max<size_t>(1, m.style->params.size());
  const Section globals = lay.place(sizeof(gpu::RsGlobals));
  const Section params = lay.place(param_slots * 16);
  const Section batches = lay.place(g.batches.size() * sizeof(gpu::RsBatch));
  const Section states = lay.place(g.states.size() * sizeof(gpu::RsState));
  if (!slot.buffer.handle() || slot.buffer.size() < lay.cursor) {
    auto b = Buffer::create(m.c, lay.cursor + lay.cursor / 2,
                            VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    if (!b) return b.error();
    slot.buffer = std::move(*b);
    if (stats) stats->ring_grew = true;
  }
  uint8_t* base = static_cast<uint8_t*>(slot.buffer.mapped());
  auto copy = [&](const Section& sec, const void* data, size_t bytes) {
    if (bytes) std::memcpy(base + sec.offset, data, bytes);
    uploaded += bytes;
  };
  gpu::RsGlobals gl{};
  gl.target = {float(width), float(height), 1.0f / float(width), 1.0f / float(height)};
  gl.window = {float(window[0]), float(window[1]), 0, 0};
  gl.light = {0.40f, 0.55f, 0.73f, 0};  // a key light above and to the right, when the program has none
  for (const auto& st : stream.states) {
    if (!(st.enables & scene::kEnableLighting) || !st.light_enables) continue;
    const int i = __builtin_ctz(st.light_enables);
    const auto& p = st.lights[size_t(i)].position;
    const float len = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    if (len > 0) gl.light = {p[0] / len, p[1] / len, p[2] / len, 1};
    break;
  }
  gl.time = {float(settings.time), float(settings.frame), 0, 0};
  copy(globals, &gl, sizeof gl);
  copy(params, m.style->params.data(), m.style->params.size() * 16);
  copy(batches, g.batches.data(), g.batches.size() * sizeof(gpu::RsBatch));
  copy(states, g.states.data(), g.states.size() * sizeof(gpu::RsState));

  const VkBuffer frame_buffer = slot.buffer.handle(), geometry = m.geometry.buffer.handle(),
                 edge_view = m.edge_view.buffer.handle();
  const std::pair<VkBuffer, const Section*> bound[kBindingCount] = {
      {frame_buffer, &globals}, {frame_buffer, &params}, {geometry, &m.g_vertices}, {frame_buffer, &batches},
      {frame_buffer, &states},  {geometry, &m.g_edges},  {edge_view, &m.v_lists},   {edge_view, &m.v_flags}};
  std::array<VkDescriptorBufferInfo, kBindingCount> bi{};
  std::array<VkWriteDescriptorSet, kBindingCount> writes{};
  for (uint32_t i = 0; i < kBindingCount; ++i) {
    bi[i] = {bound[i].first, bound[i].second->offset, bound[i].second->size};
    writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[i].dstSet = slot.set;
    writes[i].dstBinding = i;
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = i <= kParams ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[i].pBufferInfo = &bi[i];
  }
  vkUpdateDescriptorSets(d, kBindingCount, writes.data(), 0, nullptr);
  if (stats) {
    stats->textures = texture_stats;
    stats->upload_ms = msSince(t_upload);
    stats->bytes_uploaded = uploaded;
    stats->buffers_reused = reused;
  }

  const auto t_draw = Clock::now();
  RS_VK_TRY(vkResetFences(d, 1, &slot.fence));
  RS_VK_TRY(vkResetCommandBuffer(slot.cb, 0));
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  RS_VK_TRY(vkBeginCommandBuffer(slot.cb, &begin));
  VkCommandBuffer cb = slot.cb;
  const VkDescriptorSet sets[3] = {slot.set, m.style->texture_set, m.style->gbuffer_set};
  uint64_t edges_drawn = 0;
  auto draw_pass = [&](size_t p) {
    const styles::Pass& pass = m.style->style.passes[p];
    VkPipeline pipeline = m.style->pipelines[p];
    if (!pipeline) return;
    uint32_t count = 0;
    VkDeviceSize index_offset = 0;
    switch (pass.source) {
      case styles::Source::Triangles: count = uint32_t(g.triangles.size()); index_offset = m.g_triangles.offset; break;
      case styles::Source::Lines: count = uint32_t(g.lines.size()); index_offset = m.g_lines.offset; break;
      case styles::Source::Points: count = uint32_t(g.points.size()); index_offset = m.g_points.offset; break;
      case styles::Source::Edges: count = 2 * m.edge_list_at[2 * p + 1]; break;
      case styles::Source::Fullscreen: count = 3; break;
    }
    if (count == 0) return;
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
    // Set 2 (the G-buffer) only for the passes that sample it, never for
    // those that draw into it.
    const uint32_t set_count = m.style->gbuffer_set && !pass.target_gbuffer ? 3 : 2;
    vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, m.style->layout, 0, set_count, sets, 0, nullptr);
    vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, m.style->layout, 3, 1, &white_set, 0, nullptr);
    PassPush push;
    push.edge_offset = m.edge_list_at[2 * p];
    push.flags = pass.classify_gpu ? 1u : 0u;
    push.filter = pass.all_edges ? 0xffffffffu : pass.edge_filter;
    push.repeat = pass.repeat;
    push.depth_bias = pass.depth_bias;
    push.pass = uint32_t(p);
    push.cull = pass.cull == styles::Cull::Back ? 1u : pass.cull == styles::Cull::Front ? 2u : 0u;
    vkCmdPushConstants(cb, m.style->layout, VK_SHADER_STAGE_ALL_GRAPHICS, 0, sizeof push, &push);
    if (pass.depth_slope.set) {
      // In pixels of the program's window, scaled to the image. Vulkan's
      // slope factor multiplies max(|dz/dx|, |dz/dy|) (lavapipe, most
      // drivers); sqrt(2) of it bounds the depth gradient's length, which
      // is how far the depth changes per pixel across an edge in any
      // direction.
      const float px = pass.depth_slope.pixels(m.style->params) * float(height) / float(window[1]);
      vkCmdSetDepthBias(cb, 0.0f, 0.0f, std::sqrt(2.0f) * px);
    }
    const bool indexed = pass.source == styles::Source::Triangles || pass.source == styles::Source::Lines ||
                         pass.source == styles::Source::Points;
    if (indexed && pass.program_textures && m.style->program_pipelines[p][0] && pass.source != styles::Source::Lines) {
      m.drawProgramRuns(cb, pass, p, pipeline, geometry, index_offset, push, width, height);
    } else if (indexed) {
      vkCmdBindIndexBuffer(cb, geometry, index_offset, VK_INDEX_TYPE_UINT32);
      vkCmdDrawIndexed(cb, count, pass.repeat, 0, 0, 0);
    } else {
      vkCmdDraw(cb, count, pass.repeat, 0, 0);
    }
    if (pass.source == styles::Source::Edges) edges_drawn += count / 2;
  };
  if (m.style->gbuffer_set) m.recordGBuffer(cb, width, height, draw_pass);
  const Target& tg = *m.target;
  const bool msaa = tg.msaa() == 4;
  transition(cb, tg.color(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
  if (msaa) transition(cb, tg.msaaColor(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
  transition(cb, tg.depth(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL);
  VkRenderingAttachmentInfo ca{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  ca.imageView = msaa ? tg.msaaColor().view() : tg.color().view();
  ca.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  ca.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  ca.storeOp = msaa ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE;
  // "program": the program's clear colour, opaque as its window shows it.
  const std::array<float, 4> bg = m.style->style.background_program
                                      ? std::array<float, 4>{stream.clear_color[0], stream.clear_color[1], stream.clear_color[2], 1}
                                      : m.style->style.background;
  ca.clearValue.color = {{bg[0], bg[1], bg[2], bg[3]}};
  if (msaa) {
    ca.resolveMode = VK_RESOLVE_MODE_AVERAGE_BIT;
    ca.resolveImageView = tg.color().view();
    ca.resolveImageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  }
  beginRendering(m.c, cb, ca, tg.depth().view(), width, height);
  for (size_t p = 0; p < m.style->style.passes.size(); ++p)
    if (!m.style->style.passes[p].target_gbuffer) draw_pass(p);
  m.c.cmdEndRendering(cb);
  transition(cb, tg.color(), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
  tg.recordReadback(cb);
  RS_VK_TRY(vkEndCommandBuffer(cb));
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cb;
  RS_VK_TRY(vkQueueSubmit(m.c.queue(), 1, &si, slot.fence));
  RS_VK_TRY(vkWaitForFences(d, 1, &slot.fence, VK_TRUE, UINT64_MAX));
  if (stats) {
    stats->draw_ms = msSince(t_draw);
    stats->edges_drawn = edges_drawn;
  }
  const auto t_read = Clock::now();
  tg.readPixels(pixels);
  if (stats) stats->readback_ms = msSince(t_read);
  (void)frame;
  return Ok{};
}

}  // namespace restyle::vk
