#include "scene/weld.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace restyle::scene {

namespace {
constexpr uint32_t kEmpty = 0xffffffffu;
constexpr int64_t kMaxCell = (int64_t(1) << 31) - 2;

// Constants for the long-input hash: per-stripe keys (stripe s of a block
// uses kKey[s .. s + 8)), scramble keys and finishing keys.
constexpr int kStripesPerBlock = 16;
struct Keys {
  uint64_t v[kStripesPerBlock + 8 + 8 + 8];
};
constexpr Keys makeKeys() {
  Keys k{};
  uint64_t s = 0x5265737479ull;  // "Resty"
  for (uint64_t& x : k.v) {
    s += 0x9e3779b97f4a7c15ull;
    uint64_t z = s;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    x = z ^ (z >> 31);
  }
  return k;
}
constexpr Keys kKeys = makeKeys();
constexpr const uint64_t* kStripeKey = kKeys.v;
constexpr const uint64_t* kScrambleKey = kKeys.v + kStripesPerBlock + 8;
constexpr const uint64_t* kFinishKey = kKeys.v + kStripesPerBlock + 16;
constexpr uint64_t kPrime32 = 0x9E3779B1u;

// The short-input hash: four independent lanes of 8 bytes.
uint64_t hashShort(const uint8_t* p, size_t n, uint64_t seed) {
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

// The long-input hash: eight lanes, 64 bytes a stripe; each lane adds the
// product of the low and high halves of (data ^ key) and its neighbour's
// data word (so no input bit is lost to a zero product); lanes are
// scrambled after every block of 16 stripes.
#if defined(__SSE2__)
size_t accumulateLong(const uint8_t* p, size_t n, uint64_t acc_out[8], uint64_t seed) {
  __m128i acc[4];
  for (int j = 0; j < 4; ++j)
    acc[j] = _mm_set_epi64x(int64_t(mix64(seed + uint64_t(2 * j + 1))), int64_t(mix64(seed + uint64_t(2 * j))));
  const __m128i prime = _mm_set1_epi32(int32_t(kPrime32));
  const size_t block_bytes = 64 * kStripesPerBlock;
  size_t i = 0;
  auto stripe = [&](const uint8_t* q, int s) {
    for (int j = 0; j < 4; ++j) {
      const __m128i d = _mm_loadu_si128(reinterpret_cast<const __m128i*>(q + 16 * j));
      const __m128i k = _mm_loadu_si128(reinterpret_cast<const __m128i*>(kStripeKey + s + 2 * j));
      const __m128i dk = _mm_xor_si128(d, k);
      const __m128i prod = _mm_mul_epu32(dk, _mm_srli_epi64(dk, 32));
      const __m128i swapped = _mm_shuffle_epi32(d, _MM_SHUFFLE(1, 0, 3, 2));
      acc[j] = _mm_add_epi64(acc[j], _mm_add_epi64(prod, swapped));
    }
  };
  for (; i + block_bytes <= n; i += block_bytes) {
    for (int s = 0; s < kStripesPerBlock; ++s) stripe(p + i + 64 * s, s);
    for (int j = 0; j < 4; ++j) {
      __m128i a = _mm_xor_si128(acc[j], _mm_srli_epi64(acc[j], 47));
      a = _mm_xor_si128(a, _mm_loadu_si128(reinterpret_cast<const __m128i*>(kScrambleKey + 2 * j)));
      const __m128i lo = _mm_mul_epu32(a, prime);
      const __m128i hi = _mm_slli_epi64(_mm_mul_epu32(_mm_srli_epi64(a, 32), prime), 32);
      acc[j] = _mm_add_epi64(lo, hi);
    }
  }
  int s = 0;
  for (; i + 64 <= n; i += 64) stripe(p + i, s++);
  for (int j = 0; j < 4; ++j) _mm_storeu_si128(reinterpret_cast<__m128i*>(acc_out + 2 * j), acc[j]);
  return i;
}

// The same arithmetic four lanes to a register, where the CPU has AVX2.
__attribute__((target("avx2"))) size_t accumulateLongAvx2(const uint8_t* p, size_t n, uint64_t acc_out[8],
                                                          uint64_t seed) {
  __m256i acc[2];
  for (int j = 0; j < 2; ++j)
    acc[j] = _mm256_set_epi64x(int64_t(mix64(seed + uint64_t(4 * j + 3))), int64_t(mix64(seed + uint64_t(4 * j + 2))),
                               int64_t(mix64(seed + uint64_t(4 * j + 1))), int64_t(mix64(seed + uint64_t(4 * j))));
  const __m256i prime = _mm256_set1_epi32(int32_t(kPrime32));
  const size_t block_bytes = 64 * kStripesPerBlock;
  size_t i = 0;
  auto stripe = [&](const uint8_t* q, int s) __attribute__((target("avx2"))) {
    for (int j = 0; j < 2; ++j) {
      const __m256i d = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + 32 * j));
      const __m256i k = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kStripeKey + s + 4 * j));
      const __m256i dk = _mm256_xor_si256(d, k);
      const __m256i prod = _mm256_mul_epu32(dk, _mm256_srli_epi64(dk, 32));
      const __m256i swapped = _mm256_shuffle_epi32(d, _MM_SHUFFLE(1, 0, 3, 2));
      acc[j] = _mm256_add_epi64(acc[j], _mm256_add_epi64(prod, swapped));
    }
  };
  for (; i + block_bytes <= n; i += block_bytes) {
    for (int s = 0; s < kStripesPerBlock; ++s) stripe(p + i + 64 * s, s);
    for (int j = 0; j < 2; ++j) {
      __m256i a = _mm256_xor_si256(acc[j], _mm256_srli_epi64(acc[j], 47));
      a = _mm256_xor_si256(a, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kScrambleKey + 4 * j)));
      const __m256i lo = _mm256_mul_epu32(a, prime);
      const __m256i hi = _mm256_slli_epi64(_mm256_mul_epu32(_mm256_srli_epi64(a, 32), prime), 32);
      acc[j] = _mm256_add_epi64(lo, hi);
    }
  }
  int s = 0;
  for (; i + 64 <= n; i += 64) stripe(p + i, s++);
  for (int j = 0; j < 2; ++j) _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc_out + 4 * j), acc[j]);
  return i;
}
const bool kHasAvx2 = __builtin_cpu_supports("avx2");
#else
size_t accumulateLong(const uint8_t* p, size_t n, uint64_t acc[8], uint64_t seed) {
  for (int j = 0; j < 8; ++j) acc[j] = mix64(seed + uint64_t(j));
  const size_t block_bytes = 64 * kStripesPerBlock;
  size_t i = 0;
  auto stripe = [&](const uint8_t* q, int s) {
    uint64_t w[8];
    std::memcpy(w, q, 64);
    for (int j = 0; j < 8; ++j) {
      const uint64_t dk = w[j] ^ kStripeKey[s + j];
      acc[j ^ 1] += w[j];
      acc[j] += (dk & 0xffffffffu) * (dk >> 32);
    }
  };
  for (; i + block_bytes <= n; i += block_bytes) {
    for (int s = 0; s < kStripesPerBlock; ++s) stripe(p + i + 64 * s, s);
    for (int j = 0; j < 8; ++j) {
      uint64_t a = acc[j] ^ (acc[j] >> 47);
      a ^= kScrambleKey[j];
      acc[j] = a * kPrime32;
    }
  }
  int s = 0;
  for (; i + 64 <= n; i += 64) stripe(p + i, s++);
  return i;
}
#endif

}  // namespace

uint64_t hashBytes(const void* data, size_t n, uint64_t seed) {
  return hashShort(static_cast<const uint8_t*>(data), n, seed);
}

uint64_t hashBulk(const void* data, size_t n, uint64_t seed) {
  const auto* p = static_cast<const uint8_t*>(data);
  if (n < 512) return hashShort(p, n, seed);
  uint64_t acc[8];
#if defined(__SSE2__)
  const size_t done = kHasAvx2 ? accumulateLongAvx2(p, n, acc, seed) : accumulateLong(p, n, acc, seed);
#else
  const size_t done = accumulateLong(p, n, acc, seed);
#endif
  uint64_t h = mix64(seed ^ (uint64_t(n) * 0x9e3779b97f4a7c15ull));
  for (int j = 0; j < 8; ++j) h = mix64(h ^ (acc[j] + kFinishKey[j]));
  return hashShort(p + done, n - done, h);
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

void GridWelder::reset(size_t expected, double tolerance, const std::array<double, 3>* points, double probe) {
  points_ = points;
  tolerance_ = tolerance;
  radius_ = std::max(tolerance, probe);
  cell_ = radius_ > 0 ? radius_ * kCellsPerRadius : 1.0;
  inv_cell_ = 1.0 / cell_;
  miss2_ = std::numeric_limits<double>::infinity();
  // Room for the expected cells at most three quarters full: most points
  // are alone in their cell.
  size_t cap = 1024;
  while (cap * 3 < expected * 4) cap <<= 1;
  cells_.assign(cap, Cell{0, kEmpty});
  used_ = 0;
  reps_.clear();
  reps_.reserve(expected);
}

double GridWelder::nearestMiss() const {
  if (radius_ <= tolerance_) return tolerance_;
  return std::min(radius_, std::sqrt(miss2_));
}

void GridWelder::grow() {
  // The two tables trade places, so both keep their memory for next time.
  spare_.swap(cells_);
  cells_.assign(spare_.size() * 2, Cell{0, kEmpty});
  used_ = 0;
  for (const Cell& c : spare_)
    if (c.head != kEmpty) *findCell(c.tag, true) = c.head;
}

uint32_t* GridWelder::findCell(uint32_t tag, bool insert) {
  const size_t mask = cells_.size() - 1;
  for (size_t at = tag & mask;; at = (at + 1) & mask) {
    Cell& c = cells_[at];
    if (c.head == kEmpty) {
      if (!insert) return nullptr;
      c.tag = tag;
      ++used_;
      return &c.head;
    }
    if (c.tag == tag) return &c.head;
  }
}

void GridWelder::locate(const std::array<double, 3>& p, Where& w) const {
  const double r = radius_;
  for (int k = 0; k < 3; ++k) {
    const double f = p[k] * inv_cell_;
    // floor(f), clamped to what a cell coordinate holds (far beyond any
    // tolerance's cells: exact mode, or coordinates near the float limit).
    double fl;
    if (std::fabs(f) < double(kMaxCell)) {
      fl = double(int64_t(f));
      if (fl > f) fl -= 1;
    } else {
      fl = std::clamp(std::floor(f), -double(kMaxCell), double(kMaxCell));
    }
    w.cell[k] = int32_t(fl);
    const double local = p[k] - fl * cell_;  // 0 .. cell (unless clamped)
    w.near[k] = int8_t(local <= r ? -1 : (cell_ - local <= r ? 1 : 0));
  }
  if (!(r > 0)) w.near[0] = w.near[1] = w.near[2] = 0;
  w.tag = cellTag(w.cell[0], w.cell[1], w.cell[2]);
}

void GridWelder::prefetchAt(const Where& w) const {
  const size_t mask = cells_.size() - 1;
  prefetchLine(&cells_[w.tag & mask]);
  // The neighbours across the faces it is near, too (one axis at a time
  // covers most; corners are rare).
  for (int k = 0; k < 3; ++k)
    if (w.near[k]) {
      int32_t c[3] = {w.cell[0], w.cell[1], w.cell[2]};
      c[k] += w.near[k];
      prefetchLine(&cells_[cellTag(c[0], c[1], c[2]) & mask]);
    }
}

void GridWelder::prefetchHome(const Where& w) const { prefetchLine(&cells_[w.tag & (cells_.size() - 1)]); }

void GridWelder::prefetch(const std::array<double, 3>& p) const {
  Where w;
  locate(p, w);
  prefetchAt(w);
}

uint32_t GridWelder::weldAt(const std::array<double, 3>& p, const Where& w, uint32_t index, uint32_t group) {
  const double tol2 = tolerance_ * tolerance_, r2 = radius_ * radius_;
  double miss2 = miss2_;
  uint32_t best = kEmpty;
  auto scan = [&](uint32_t head) {
    for (uint32_t r = head; r != kEmpty; r = reps_[r].next) {
      const Rep& rep = reps_[r];
      if (rep.group != group) continue;
      const double ddx = rep.p[0] - p[0], ddy = rep.p[1] - p[1], ddz = rep.p[2] - p[2];
      const double d2 = ddx * ddx + ddy * ddy + ddz * ddz;
      if (d2 <= tol2) {
        if (rep.index < best) best = rep.index;
      } else if (d2 <= r2 && d2 < miss2) {
        miss2 = d2;
      }
    }
  };
  // The home cell: found, or where it would go.
  if (used_ * 4 >= cells_.size() * 3) grow();
  const size_t mask = cells_.size() - 1;
  size_t home = w.tag & mask;
  while (cells_[home].head != kEmpty && cells_[home].tag != w.tag) home = (home + 1) & mask;
  scan(cells_[home].head);
  if (w.near[0] | w.near[1] | w.near[2]) {
    for (int dz = 0; dz < 2; ++dz) {
      if (dz && !w.near[2]) break;
      for (int dy = 0; dy < 2; ++dy) {
        if (dy && !w.near[1]) break;
        for (int dx = 0; dx < 2; ++dx) {
          if (dx && !w.near[0]) break;
          if (!(dx | dy | dz)) continue;
          const uint32_t tag =
              cellTag(w.cell[0] + dx * w.near[0], w.cell[1] + dy * w.near[1], w.cell[2] + dz * w.near[2]);
          if (tag == w.tag) continue;  // the same chain as home
          if (const uint32_t* head = findCell(tag, false)) scan(*head);
        }
      }
    }
  }
  if (best != kEmpty) return best;
  miss2_ = miss2;  // p becomes a representative: its distances count
  Cell& c = cells_[home];
  if (c.head == kEmpty) {
    c.tag = w.tag;
    ++used_;
  }
  reps_.push_back({p, index, c.head, group});
  c.head = uint32_t(reps_.size() - 1);
  return index;
}

uint32_t GridWelder::weld(const std::array<double, 3>& p, uint32_t index, uint32_t group) {
  Where w;
  locate(p, w);
  return weldAt(p, w, index, group);
}

void GridWelder::weldRange(uint32_t first, uint32_t n, uint32_t group, uint32_t* rep) {
  // A ring of points located ahead, their cells prefetched.
  constexpr uint32_t kAhead = 16;
  Where ring[kAhead];
  auto ahead = [&](uint32_t i) {
    const std::array<double, 3>& p = points_[first + i];
    if (std::isnan(p[0])) return;
    Where& w = ring[i % kAhead];
    locate(p, w);
    prefetchAt(w);
  };
  for (uint32_t i = 0; i < std::min(n, kAhead); ++i) ahead(i);
  for (uint32_t i = 0; i < n; ++i) {
    const std::array<double, 3>& p = points_[first + i];
    if (std::isnan(p[0])) {
      rep[i] = kSkipped;
    } else {
      rep[i] = weldAt(p, ring[i % kAhead], first + i, group);
    }
    if (i + kAhead < n) ahead(i + kAhead);
  }
}

}  // namespace restyle::scene
