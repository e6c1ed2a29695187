// The FrameCache: object-space meshes by content key, least recently used
// dropped first once over the byte budget, and the working memory of the
// last frame built through it.
#include "scene/build_internal.h"

namespace restyle::scene {

FrameCache::Work& FrameCache::work() {
  if (!work_) work_ = std::make_shared<Work>();
  return *work_;
}

void FrameCache::clear() {
  lru_.clear();
  map_.clear();
  bytes_ = 0;
  work_.reset();
}

std::shared_ptr<const FrameCache::Mesh> FrameCache::find(uint64_t key) {
  auto it = map_.find(key);
  if (it == map_.end()) return nullptr;
  lru_.splice(lru_.begin(), lru_, it->second.first);
  return it->second.second;
}

namespace {
template <class Map, class List>
void evict(Map& map, List& lru, size_t& bytes, size_t max_bytes) {
  // Drop the least recently used, but never the newest entry (the frame
  // being built holds it).
  while (bytes > max_bytes && lru.size() > 1) {
    const uint64_t victim = lru.back();
    auto it = map.find(victim);
    bytes -= it->second.second->bytes();
    map.erase(it);
    lru.pop_back();
  }
}
}  // namespace

// Evicted meshes stay alive while a frame being built holds them.
std::shared_ptr<const FrameCache::Mesh> FrameCache::insert(uint64_t key, Mesh&& mesh) {
  return insert(key, std::make_shared<Mesh>(std::move(mesh)));
}

std::shared_ptr<const FrameCache::Mesh> FrameCache::insert(uint64_t key, std::shared_ptr<Mesh> m) {
  const size_t b = m->bytes();
  if (auto it = map_.find(key); it != map_.end()) {
    bytes_ -= it->second.second->bytes();
    lru_.erase(it->second.first);
    map_.erase(it);
  }
  lru_.push_front(key);
  map_[key] = {lru_.begin(), m};
  bytes_ += b;
  evict(map_, lru_, bytes_, max_bytes_);
  return m;
}

void FrameCache::refresh(uint64_t key) {
  auto it = map_.find(key);
  if (it == map_.end()) return;
  // bytes_ holds the sum of every entry's bytes() as last counted; recount all.
  size_t total = 0;
  for (const auto& [k, v] : map_) total += v.second->bytes();
  bytes_ = total;
  lru_.splice(lru_.begin(), lru_, it->second.first);
  evict(map_, lru_, bytes_, max_bytes_);
}

}  // namespace restyle::scene
