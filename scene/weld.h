// Welding points within a tolerance with a hash grid, and hashing (internal
// to scene/).
//
// The grid's cells are 32 search radii wide (the radius is the tolerance,
// or the probe distance when that is larger), so a point is within one
// radius of at most one face of its cell per axis: it looks in its own cell
// and in the neighbour across each face it is near (1 cell usually, 8 at
// most). Any earlier point within the tolerance is found wherever the two
// fall relative to the cells. A point welds to the earliest representative
// within the tolerance (so the result does not depend on the cells, and a
// point met again welds where it welded before); two points that weld are
// never farther apart than twice the tolerance.
//
// Representatives are always more than the tolerance apart (a point within
// the tolerance of one welds to it). With a probe distance, the welder also
// measures how far apart they are: nearestMiss() is the smallest distance
// between two representatives, or at least the probe distance; the Frame
// builder uses it to prove that a transformed object cannot weld to itself.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace restyle::scene {

// A fast 64-bit hash step (splitmix64's finalizer).
inline uint64_t mix64(uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x;
}

// Fetches the cache line holding p. (An asm statement: a function that
// only calls __builtin_prefetch can be taken for a pure function, and calls
// to it dropped.)
inline void prefetchLine(const void* p) {
#if defined(__x86_64__) || defined(__i386__)
  asm volatile("prefetcht0 %0" : : "m"(*static_cast<const char*>(p)));
#else
  __builtin_prefetch(p);
#endif
}

// Hashes bytes (8 at a time); seed chains calls. Object ids come from it:
// its values are kept from version to version.
uint64_t hashBytes(const void* data, size_t n, uint64_t seed);
// Hashes bytes for cache keys: long inputs go through eight 64-bit lanes of
// multiply-accumulate (AVX2 or SSE2 where available), at memory speed.
uint64_t hashBulk(const void* data, size_t n, uint64_t seed);

// The tolerance for a set of points: relative to the extent of their
// bounding box (scale-invariant), and never below a few float ulps of the
// largest coordinate (so far-from-origin geometry still welds what float
// rounding separated).
double weldTolerance(double relative, const double* lo, const double* hi);

class GridWelder {
 public:
  static constexpr double kCellsPerRadius = 32.0;
  static constexpr uint32_t kSkipped = 0xffffffffu;

  // Starts a new weld of about `expected` representatives. tolerance 0
  // welds exact duplicates only. probe > tolerance also measures the
  // distances between representatives up to probe (nearestMiss). `points`
  // is the array weldRange() indexes (it must stay alive and unchanged
  // until the next reset), or null. Reuses its memory across calls.
  void reset(size_t expected, double tolerance, const std::array<double, 3>* points = nullptr, double probe = 0);

  // Returns the representative of p: the earliest representative of the
  // same group within the tolerance, else `index` (p becomes a
  // representative under that number; numbers must increase from call to
  // call). Points of different groups never weld. p must be finite.
  uint32_t weld(const std::array<double, 3>& p, uint32_t index, uint32_t group = 0);
  // Fetches the cells weld(p) will read.
  void prefetch(const std::array<double, 3>& p) const;
  // The same in two steps: where p falls (computed once), then the weld.
  struct Where {
    int32_t cell[3];
    uint32_t tag;    // of the home cell
    int8_t near[3];  // -1 / +1: within the radius of the lower / upper face; 0: neither
  };
  void locate(const std::array<double, 3>& p, Where& w) const;
  void prefetchHome(const Where& w) const;
  uint32_t weldAt(const std::array<double, 3>& p, const Where& w, uint32_t index, uint32_t group = 0);

  // Welds points[first .. first + n) in order, each result into rep[i], each
  // point numbered by its index; a point whose x is NaN is skipped (rep
  // kSkipped). Looks ahead to fetch the cells early.
  void weldRange(uint32_t first, uint32_t n, uint32_t group, uint32_t* rep);

  // The smallest distance between two representatives found so far within
  // the probe distance; the probe distance (or more) when none.
  double nearestMiss() const;
  size_t representatives() const { return reps_.size(); }

 private:
  // 8 bytes: 32 bits of the hash of the cell's coordinates (which also
  // place it in the table) and its first representative. Two cells with
  // the same bits share one chain, which only costs distance tests.
  struct Cell {
    uint32_t tag, head;  // head kEmpty: unused slot
  };
  struct Rep {
    std::array<double, 3> p;
    uint32_t index, next, group;
  };
  void prefetchAt(const Where& w) const;
  uint32_t* findCell(uint32_t tag, bool insert);
  static uint32_t cellTag(int32_t x, int32_t y, int32_t z) {
    return uint32_t(mix64((uint64_t(uint32_t(x)) << 32 | uint32_t(y)) * 0x9e3779b97f4a7c15ull ^ uint32_t(z)) >> 32);
  }
  void grow();

  const std::array<double, 3>* points_ = nullptr;
  double tolerance_ = 0, radius_ = 0, cell_ = 1, inv_cell_ = 1;
  double miss2_ = 0;  // smallest squared distance found in (tolerance, radius]
  std::vector<Cell> cells_, spare_;
  size_t used_ = 0;
  std::vector<Rep> reps_;
};

}  // namespace restyle::scene
