// The program's own textures (scene::ProgramTexture, mirrored by
// intercept/textures.h) on the device, for the styles that sample them.
//
// Set 3 of every pipeline layout is one binding: an array of
// kProgramTextureSlots combined image samplers, rs_program_textures in
// shaders/restyle.glsl. Element 0 is a white texel; element i + 1 is the
// frame's texture i (Stream::textures order, the slot scene/gpu.cpp puts in
// RsState); a frame with more textures draws the rest untextured. Each
// texture version is uploaded once (level 0 and, for mipmapped minifying
// filters, a box-filtered chain) and stays resident while frames use it;
// one unused for three frames is freed (by then no frame in flight can
// sample it: the renderer waits for each frame slot before reusing it).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "scene/gpu.h"
#include "scene/stream.h"
#include "vk/context.h"
#include "vk/resources.h"

namespace restyle::vk {

constexpr uint32_t kProgramTextureSlots = RS_PROGRAM_TEXTURES;

struct ProgramTextureStats {
  uint32_t used = 0;           // textures the frame samples (in slots)
  uint32_t uploaded = 0;       // of them, uploaded for this frame
  uint64_t uploaded_bytes = 0; // their texel bytes, all levels
  uint64_t resident_bytes = 0; // held on the device after this frame
};

class ProgramTextures {
 public:
  // One descriptor set per frame slot of the renderer.
  static Result<std::unique_ptr<ProgramTextures>> create(Context& context, uint32_t frame_slots);
  ~ProgramTextures();
  ProgramTextures(const ProgramTextures&) = delete;
  ProgramTextures& operator=(const ProgramTextures&) = delete;

  VkDescriptorSetLayout layout() const { return layout_; }
  VkDescriptorSet set(uint32_t slot) const { return sets_[slot]; }
  // Points frame slot `slot`'s set at the frame's textures, uploading those
  // not resident. The set must not be in use by a pending command buffer.
  Status update(uint32_t slot, const std::vector<scene::ProgramTexture>& textures, uint64_t frame,
                ProgramTextureStats& stats);

 private:
  explicit ProgramTextures(Context& c) : c_(c) {}
  struct Resident {
    Image image;
    uint64_t last_frame = 0;
    uint64_t bytes = 0;
  };
  Result<VkSampler> samplerFor(const scene::ProgramTexture& t, bool mipmapped);
  void evict(uint64_t frame);

  Context& c_;
  VkDescriptorSetLayout layout_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  std::vector<VkDescriptorSet> sets_;
  Image white_;
  VkSampler white_sampler_ = VK_NULL_HANDLE;
  std::unordered_map<uint64_t, Resident> resident_;  // by texture version
  std::map<std::tuple<uint32_t, uint32_t, uint32_t, uint32_t, bool>, VkSampler> samplers_;
  uint64_t resident_bytes_ = 0;
};

// The RGBA8 mip chain of a texture for its filters: level 0 alone, or down
// to 1x1 by 2x2 box filtering (odd sizes take the last row or column once).
std::vector<std::vector<uint8_t>> programTextureLevels(const scene::ProgramTexture& t);

}  // namespace restyle::vk
