#include "scene/weld.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>

namespace restyle::scene {

namespace {
constexpr uint32_t kEmpty = 0xffffffffu;
constexpr int64_t kMaxCell = (int64_t(1) << 31) - 2;
}  // namespace

uint64_t hashBytes(const void* data, size_t n, uint64_t seed) {
  // Four independent lanes of 8 bytes, so long inputs hash at memory speed.
  const auto* p = static_cast<const uint8_t*>(data);
  uint64_t l[4] = {seed ^ 0x9e3779b97f4a7c15ull, seed + 0xc2b2ae3d27d4eb4full, ~seed, seed * 0x165667b19e3779f9ull};
  size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    uint64_t w[4];
    std::memcpy(w, p + i, 32);
    for (int k = 0; k < 4; ++k) l[k] = (l[k] ^ w[k]) * 0x9fb21c651e98df25ull + (l[k] >> 29);
  }
  uint64_t h = mix64(l[0]) ^ mix64(l[1] + 1) ^ mix64(l[2] + 2) ^ mix64(l[3] + 3) ^ (n * 0x9e3779b97f4a7c15ull);
  for (; i + 8 <= n; i += 8) {
    uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = mix64(h ^ w) + 0x9e3779b97f4a7c15ull;
  }
  uint64_t tail = 0;
  if (n > i) std::memcpy(&tail, p + i, n - i);  // p may be null when n == 0
  return mix64(h ^ tail ^ (uint64_t(n - i) << 56));
}

double weldTolerance(double relative, const double* lo, const double* hi) {
  double extent2 = 0, largest = 0;
  for (int k = 0; k < 3; ++k) {
    if (!(hi[k] >= lo[k])) return 0;  // no points
    extent2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    largest = std::max({largest, std::fabs(lo[k]), std::fabs(hi[k])});
  }
  return std::max(relative * std::sqrt(extent2), 8.0 * FLT_EPSILON * largest);
}

void GridWelder::reset(size_t expected, double tolerance) {
  tolerance_ = tolerance;
  cell_ = tolerance > 0 ? tolerance * kCellsPerTolerance : 1.0;
  inv_cell_ = 1.0 / cell_;
  // Sized for a fraction of the points and grown as needed: most inputs
  // repeat their points, and a table much larger than the caches costs a
  // miss per probe.
  size_t cap = 1024;
  while (cap < expected / 2) cap <<= 1;
  cells_.assign(cap, Cell{0, 0, 0, kEmpty});
  used_ = 0;
  reps_.clear();
}

void GridWelder::grow() {
  std::vector<Cell> old;
  old.swap(cells_);
  cells_.assign(old.size() * 2, Cell{0, 0, 0, kEmpty});
  used_ = 0;
  for (const Cell& c : old)
    if (c.head != kEmpty) *findCell(c.x, c.y, c.z, true) = c.head;
}

uint32_t* GridWelder::findCell(int32_t x, int32_t y, int32_t z, bool insert) {
  const size_t mask = cells_.size() - 1;
  size_t at = mix64((uint64_t(uint32_t(x)) << 32 | uint32_t(y)) * 0x9e3779b97f4a7c15ull ^ uint32_t(z)) & mask;
  for (;;) {
    Cell& c = cells_[at];
    if (c.head == kEmpty) {
      if (!insert) return nullptr;
      c = {x, y, z, kEmpty};
      ++used_;
      return &c.head;
    }
    if (c.x == x && c.y == y && c.z == z) return &c.head;
    at = (at + 1) & mask;
  }
}

uint32_t GridWelder::weld(const std::array<double, 3>& p, uint32_t index, uint32_t group) {
  int32_t cell[3];
  int near[3];  // -1 / +1: within a tolerance of the lower / upper face; 0: neither
  for (int k = 0; k < 3; ++k) {
    const double f = p[k] * inv_cell_;
    const double fl = std::floor(f);
    cell[k] = int32_t(std::clamp(fl, -double(kMaxCell), double(kMaxCell)));
    const double local = (p[k] - fl * cell_);  // 0 .. cell
    near[k] = tolerance_ > 0 && local <= tolerance_ ? -1 : (tolerance_ > 0 && cell_ - local <= tolerance_ ? 1 : 0);
  }
  const double tol2 = tolerance_ * tolerance_;
  for (int dz = 0; dz < 2; ++dz) {
    if (dz && !near[2]) break;
    for (int dy = 0; dy < 2; ++dy) {
      if (dy && !near[1]) break;
      for (int dx = 0; dx < 2; ++dx) {
        if (dx && !near[0]) break;
        const uint32_t* head = findCell(cell[0] + dx * near[0], cell[1] + dy * near[1], cell[2] + dz * near[2], false);
        for (uint32_t r = head ? *head : kEmpty; r != kEmpty; r = reps_[r].next) {
          const Rep& rep = reps_[r];
          if (rep.group != group) continue;
          const double ddx = rep.p[0] - p[0], ddy = rep.p[1] - p[1], ddz = rep.p[2] - p[2];
          if (ddx * ddx + ddy * ddy + ddz * ddz <= tol2) return rep.index;
        }
      }
    }
  }
  if (used_ * 2 >= cells_.size()) grow();
  uint32_t* head = findCell(cell[0], cell[1], cell[2], true);
  reps_.push_back({p, index, *head, group});
  *head = uint32_t(reps_.size() - 1);
  return index;
}

}  // namespace restyle::scene
