#include "vk/program_textures.h"

#include <algorithm>
#include <array>

#include "vk/pipeline.h"

namespace restyle::vk {

namespace {

// GL enum values, as scene::ProgramTexture keeps them.
constexpr uint32_t kNearest = 0x2600, kNearestMipmapNearest = 0x2700, kLinearMipmapNearest = 0x2701,
                   kNearestMipmapLinear = 0x2702, kLinearMipmapLinear = 0x2703;
constexpr uint32_t kRepeat = 0x2901, kMirroredRepeat = 0x8370, kClampToBorder = 0x812D;

bool mipmappedFilter(uint32_t min) { return min >= kNearestMipmapNearest && min <= kLinearMipmapLinear; }

VkSamplerAddressMode addressMode(uint32_t wrap) {
  switch (wrap) {
    case kRepeat: return VK_SAMPLER_ADDRESS_MODE_REPEAT;
    case kMirroredRepeat: return VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
    case kClampToBorder: return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER;
    default: return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;  // GL_CLAMP_TO_EDGE, and GL_CLAMP (no border texels here)
  }
}

}  // namespace

std::vector<std::vector<uint8_t>> programTextureLevels(const scene::ProgramTexture& t) {
  std::vector<std::vector<uint8_t>> levels;
  if (!t.rgba) return levels;
  levels.push_back(*t.rgba);
  if (!mipmappedFilter(t.min_filter)) return levels;
  uint32_t w = t.width, h = t.height;
  while (w > 1 || h > 1) {
    const uint32_t nw = std::max(1u, w / 2), nh = std::max(1u, h / 2);
    const std::vector<uint8_t>& src = levels.back();
    std::vector<uint8_t> dst(size_t(nw) * nh * 4);
    for (uint32_t y = 0; y < nh; ++y)
      for (uint32_t x = 0; x < nw; ++x) {
        const uint32_t x0 = std::min(2 * x, w - 1), x1 = std::min(2 * x + 1, w - 1);
        const uint32_t y0 = std::min(2 * y, h - 1), y1 = std::min(2 * y + 1, h - 1);
        for (int k = 0; k < 4; ++k) {
          const uint32_t sum = src[(size_t(y0) * w + x0) * 4 + k] + src[(size_t(y0) * w + x1) * 4 + k] +
                               src[(size_t(y1) * w + x0) * 4 + k] + src[(size_t(y1) * w + x1) * 4 + k];
          dst[(size_t(y) * nw + x) * 4 + k] = uint8_t((sum + 2) / 4);
        }
      }
    levels.push_back(std::move(dst));
    w = nw;
    h = nh;
  }
  return levels;
}

// At most this many textures resident at once (each has its own set); over
// it, a texture is drawn untextured.
constexpr uint32_t kMaxResident = 4096;

Result<std::unique_ptr<ProgramTextures>> ProgramTextures::create(Context& c) {
  std::unique_ptr<ProgramTextures> p(new ProgramTextures(c));
  const VkDescriptorSetLayoutBinding b{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT,
                                       nullptr};
  VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  li.bindingCount = 1;
  li.pBindings = &b;
  RS_VK_TRY(vkCreateDescriptorSetLayout(c.device(), &li, nullptr, &p->layout_));
  const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, kMaxResident + 1};
  VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  pi.maxSets = kMaxResident + 1;
  pi.poolSizeCount = 1;
  pi.pPoolSizes = &size;
  RS_VK_TRY(vkCreateDescriptorPool(c.device(), &pi, nullptr, &p->pool_));
  styles::TextureImage white;
  white.width = white.height = 1;
  white.levels = {{255, 255, 255, 255}};
  auto image = uploadTexture(c, white);
  if (!image) return image.error();
  p->white_ = std::move(*image);
  scene::ProgramTexture nearest;
  nearest.min_filter = nearest.mag_filter = kNearest;
  auto sampler = p->samplerFor(nearest, false);
  if (!sampler) return sampler.error();
  auto set = p->setFor(*sampler, p->white_.view());
  if (!set) return set.error();
  p->white_set_ = *set;
  return p;
}

Result<VkDescriptorSet> ProgramTextures::setFor(VkSampler sampler, VkImageView view) {
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = pool_;
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &layout_;
  VkDescriptorSet set = VK_NULL_HANDLE;
  RS_VK_TRY(vkAllocateDescriptorSets(c_.device(), &ai, &set));
  const VkDescriptorImageInfo info{sampler, view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = set;
  w.dstBinding = 0;
  w.descriptorCount = 1;
  w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  w.pImageInfo = &info;
  vkUpdateDescriptorSets(c_.device(), 1, &w, 0, nullptr);
  return set;
}

ProgramTextures::~ProgramTextures() {
  VkDevice d = c_.device();
  for (auto& [key, sampler] : samplers_) vkDestroySampler(d, sampler, nullptr);
  if (pool_) vkDestroyDescriptorPool(d, pool_, nullptr);
  if (layout_) vkDestroyDescriptorSetLayout(d, layout_, nullptr);
}

Result<VkSampler> ProgramTextures::samplerFor(const scene::ProgramTexture& t, bool mipmapped) {
  const auto key = std::make_tuple(t.min_filter, t.mag_filter, t.wrap_s, t.wrap_t, mipmapped);
  if (auto it = samplers_.find(key); it != samplers_.end()) return it->second;
  VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  si.magFilter = t.mag_filter == kNearest ? VK_FILTER_NEAREST : VK_FILTER_LINEAR;
  const bool min_nearest =
      t.min_filter == kNearest || t.min_filter == kNearestMipmapNearest || t.min_filter == kNearestMipmapLinear;
  si.minFilter = min_nearest ? VK_FILTER_NEAREST : VK_FILTER_LINEAR;
  si.mipmapMode = t.min_filter == kNearestMipmapLinear || t.min_filter == kLinearMipmapLinear
                      ? VK_SAMPLER_MIPMAP_MODE_LINEAR
                      : VK_SAMPLER_MIPMAP_MODE_NEAREST;
  si.addressModeU = addressMode(t.wrap_s);
  si.addressModeV = addressMode(t.wrap_t);
  si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  si.borderColor = VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK;  // GL's default border colour
  si.maxLod = mipmapped ? VK_LOD_CLAMP_NONE : 0.0f;           // GL without mipmaps samples level 0 only
  VkSampler sampler = VK_NULL_HANDLE;
  RS_VK_TRY(vkCreateSampler(c_.device(), &si, nullptr, &sampler));
  samplers_[key] = sampler;
  return sampler;
}

void ProgramTextures::evict(uint64_t frame) {
  for (auto it = resident_.begin(); it != resident_.end();) {
    if (it->second.last_frame + 3 <= frame) {
      resident_bytes_ -= it->second.bytes;
      vkFreeDescriptorSets(c_.device(), pool_, 1, &it->second.set);
      it = resident_.erase(it);
    } else {
      ++it;
    }
  }
}

Status ProgramTextures::update(const std::vector<scene::ProgramTexture>& textures, uint64_t frame,
                               ProgramTextureStats& stats) {
  stats = {};
  frame_sets_.assign(textures.size(), white_set_);
  for (size_t i = 0; i < textures.size(); ++i) {
    const scene::ProgramTexture& t = textures[i];
    const Key key{t.version, t.min_filter, t.mag_filter, t.wrap_s, t.wrap_t};
    auto it = resident_.find(key);
    if (it == resident_.end()) {
      if (resident_.size() >= kMaxResident) continue;  // drawn untextured
      styles::TextureImage image;
      image.width = t.width;
      image.height = t.height;
      image.levels = programTextureLevels(t);
      auto up = uploadTexture(c_, image);
      if (!up) return up.error();
      Resident r;
      r.image = std::move(*up);
      for (const auto& level : image.levels) r.bytes += level.size();
      auto sampler = samplerFor(t, r.image.desc().levels > 1);
      if (!sampler) return sampler.error();
      auto set = setFor(*sampler, r.image.view());
      if (!set) return set.error();
      r.set = *set;
      stats.uploaded++;
      stats.uploaded_bytes += r.bytes;
      resident_bytes_ += r.bytes;
      it = resident_.emplace(key, std::move(r)).first;
    }
    it->second.last_frame = frame;
    frame_sets_[i] = it->second.set;
  }
  stats.used = uint32_t(textures.size());
  evict(frame);
  stats.resident_bytes = resident_bytes_;
  return Ok{};
}

}  // namespace restyle::vk
