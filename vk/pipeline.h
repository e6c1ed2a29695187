// A style turned into Vulkan objects: its textures (generated, uploaded),
// the descriptor set that holds them, and one graphics pipeline per pass,
// compiled from the pass's GLSL with the style's params and textures
// declared in a generated preamble (see shaders/restyle.glsl).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "styles/style.h"
#include "vk/compiler.h"
#include "vk/resources.h"

namespace restyle::vk {

// Push constants of every pass (shaders/restyle.glsl: RsPass).
struct PassPush {
  uint32_t edge_offset = 0;  // first entry of this pass's list in the edge-list buffer
  uint32_t flags = 0;        // bit 0: the GPU decides silhouettes
  uint32_t filter = 0;       // the pass's RS_EDGE_* filter (all bits when all edges)
  uint32_t repeat = 1;
  float depth_bias = 0;
  uint32_t pass = 0;
  uint32_t cull = 0;         // 0 none, 1 back, 2 front (decided in the fragment shader)
  uint32_t texture_slot = 0;  // program_textures passes: the draw's texture (scene::ProgramRun::slot)
};
static_assert(sizeof(PassPush) == 32);

// The G-buffer of styles with target = "gbuffer" passes (shaders/gbuffer.frag:
// eye-space normal, linear depth), always single-sampled.
constexpr VkFormat kGBufferFormat = VK_FORMAT_R32G32B32A32_SFLOAT;

struct StyleObjects {
  VkDevice device = VK_NULL_HANDLE;
  styles::Style style;
  std::vector<std::array<float, 4>> params;  // current values, in style.params order
  std::vector<Image> textures;
  std::vector<VkSampler> samplers;
  VkDescriptorSetLayout texture_layout = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkDescriptorSet texture_set = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  std::vector<VkPipeline> pipelines;  // one per pass
  // program_textures passes: a pipeline per blending the program used
  // (styles::Blend order), depth test and writes dynamic; pipelines[p] is
  // the one of the pass's own blend. Empty for the other passes.
  std::vector<std::array<VkPipeline, 4>> program_pipelines;
  // Set 2, only when style.usesGBuffer(): rsGBuffer, the renderer's
  // G-buffer image (writeGBufferDescriptor points it at one).
  VkDescriptorSetLayout gbuffer_layout = VK_NULL_HANDLE;
  VkDescriptorSetLayout empty_layout = VK_NULL_HANDLE;  // set 2 of styles without a G-buffer
  VkDescriptorPool gbuffer_pool = VK_NULL_HANDLE;
  VkDescriptorSet gbuffer_set = VK_NULL_HANDLE;
  VkSampler gbuffer_sampler = VK_NULL_HANDLE;
  VkImageView gbuffer_view = VK_NULL_HANDLE;  // what gbuffer_set points at now
  VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
  ~StyleObjects();
};

// Builds everything for style. frame_layout is set 0 (the Frame's buffers),
// program_layout set 3 (the program's textures, vk/program_textures.h).
// Compile errors come back as "file:line: message" lines in Error::reason.
Result<std::unique_ptr<StyleObjects>> buildStyleObjects(Context& context, ShaderCompiler& compiler,
                                                        const std::vector<std::string>& shader_dirs,
                                                        VkDescriptorSetLayout frame_layout,
                                                        VkDescriptorSetLayout program_layout, const styles::Style& style,
                                                        VkSampleCountFlagBits samples);

// Points the style's G-buffer set at view (in SHADER_READ_ONLY_OPTIMAL when
// sampled). The set must not be in use by a pending command buffer.
void writeGBufferDescriptor(StyleObjects& objects, VkImageView view);

// The preamble a pass's shaders are compiled with.
std::string passPreamble(const styles::Style& style, const styles::Pass& pass);

// Uploads a generated texture (all levels and layers) and leaves it in
// SHADER_READ_ONLY_OPTIMAL layout.
Result<Image> uploadTexture(Context& context, const styles::TextureImage& image);

}  // namespace restyle::vk
