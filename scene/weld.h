// Welding points within a tolerance with a hash grid (internal to scene/).
//
// The grid's cells are kCellsPerTolerance tolerances wide, so a point is
// within one tolerance of at most one face of its cell per axis: it looks in
// its own cell and in the neighbour across each face it is near (1 cell
// usually, 8 at most). Any earlier point within the tolerance is found
// wherever the two fall relative to the cells; a point welds to the first
// representative found within the tolerance, so two points that weld are
// never farther apart than twice the tolerance.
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

// Hashes bytes (8 at a time); seed chains calls.
uint64_t hashBytes(const void* data, size_t n, uint64_t seed);

// The tolerance for a set of points: relative to the extent of their
// bounding box (scale-invariant), and never below a few float ulps of the
// largest coordinate (so far-from-origin geometry still welds what float
// rounding separated).
double weldTolerance(double relative, const double* lo, const double* hi);

class GridWelder {
 public:
  static constexpr double kCellsPerTolerance = 16.0;

  // Starts a new weld of about `expected` points. tolerance 0 welds exact
  // duplicates only. Reuses its memory across calls.
  void reset(size_t expected, double tolerance);

  // Returns the representative index of p: an earlier point's index when one
  // lies within the tolerance in the same group, else `index` itself (p
  // becomes a representative). Points of different groups never weld.
  // p must be finite.
  uint32_t weld(const std::array<double, 3>& p, uint32_t index, uint32_t group = 0);


 private:
  // 16 bytes: cell coordinates fit in 32 bits (the tolerance is at least a
  // few ulps of the coordinates; exact mode clamps, and a shared chain only
  // costs a distance test). Groups share cells and are told apart per point.
  struct Cell {
    int32_t x, y, z;
    uint32_t head;  // first representative in the cell (kEmpty: unused slot)
  };
  struct Rep {
    std::array<double, 3> p;
    uint32_t index, next, group;
  };
  uint32_t* findCell(int32_t x, int32_t y, int32_t z, bool insert);
  void grow();

  double tolerance_ = 0, cell_ = 1, inv_cell_ = 1;
  std::vector<Cell> cells_;
  size_t used_ = 0;
  std::vector<Rep> reps_;
};

}  // namespace restyle::scene
