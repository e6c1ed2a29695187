// The program's own textures (scene::ProgramTexture, mirrored by
// intercept/textures.h) on the device, for the styles that sample them.
//
// Set 3 of every pipeline layout is one combined image sampler,
// rs_program_texture in shaders/restyle.glsl. Each resident texture has its
// own set, and so does a white texel; a pass that follows the program binds
// the set of each run's texture (scene::ProgramRun::slot: 1 + the
// texture's index in Stream::textures, 0 none) before drawing the run, so a
// frame may sample any number of textures. Each texture version is
// uploaded once (level 0 and, for mipmapped minifying filters, a
// box-filtered chain) and stays resident while frames use it; one unused
// for three frames is freed (by then no frame in flight can sample it: the
// renderer waits for each frame slot before reusing it).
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

struct ProgramTextureStats {
  uint32_t used = 0;           // textures the frame samples
  uint32_t uploaded = 0;       // of them, uploaded for this frame
  uint64_t uploaded_bytes = 0; // their texel bytes, all levels
  uint64_t resident_bytes = 0; // held on the device after this frame
};

class ProgramTextures {
 public:
  static Result<std::unique_ptr<ProgramTextures>> create(Context& context);
  ~ProgramTextures();
  ProgramTextures(const ProgramTextures&) = delete;
  ProgramTextures& operator=(const ProgramTextures&) = delete;

  VkDescriptorSetLayout layout() const { return layout_; }
  // Makes the frame's textures resident (uploading those that are not) and
  // remembers their sets for set(); frees those unused for three frames.
  Status update(const std::vector<scene::ProgramTexture>& textures, uint64_t frame, ProgramTextureStats& stats);
  // The set of slot `slot` of the last update (0, or past its textures: white).
  VkDescriptorSet set(uint32_t slot) const { return slot && slot <= frame_sets_.size() ? frame_sets_[slot - 1] : white_set_; }

 private:
  explicit ProgramTextures(Context& c) : c_(c) {}
  struct Resident {
    Image image;
    VkDescriptorSet set = VK_NULL_HANDLE;
    uint64_t last_frame = 0;
    uint64_t bytes = 0;
  };
  using Key = std::tuple<uint64_t, uint32_t, uint32_t, uint32_t, uint32_t>;  // version, min, mag, wrap s, wrap t
  Result<VkSampler> samplerFor(const scene::ProgramTexture& t, bool mipmapped);
  Result<VkDescriptorSet> setFor(VkSampler sampler, VkImageView view);
  void evict(uint64_t frame);

  Context& c_;
  VkDescriptorSetLayout layout_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  Image white_;
  VkDescriptorSet white_set_ = VK_NULL_HANDLE;
  std::map<Key, Resident> resident_;
  std::map<std::tuple<uint32_t, uint32_t, uint32_t, uint32_t, bool>, VkSampler> samplers_;
  std::vector<VkDescriptorSet> frame_sets_;  // the last update's, by slot - 1
  uint64_t resident_bytes_ = 0;
};

// The RGBA8 mip chain of a texture for its filters: level 0 alone, or down
// to 1x1 by 2x2 box filtering (odd sizes take the last row or column once).
std::vector<std::vector<uint8_t>> programTextureLevels(const scene::ProgramTexture& t);

}  // namespace restyle::vk
