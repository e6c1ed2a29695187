// Procedural style textures: colour ramps, tonal art maps and paper grain,
// generated at load time so that a style needs no binary assets.
//
// The tonal art map follows Praun, Hoppe, Webb and Finkelstein, "Real-Time
// Hatching" (SIGGRAPH 2001), §4: strokes are added one at a time, each the
// best of a few random candidates (the one that darkens the image most, so
// strokes spread evenly), to the coarsest mip level first and from there to
// every finer level and every darker tone. Each level is filled until it
// reaches the tone's target darkness, with strokes of (nearly) the same width
// in texels at every level, so that a tone keeps its darkness across the mip
// chain; a tone is snapshotted when all its levels are full, so each tone's
// strokes are a superset of the lighter tones' ("nesting"). Levels too small
// for strokes are box-filtered from the level above, which keeps the mean.
//
// All randomness comes from a splitmix64 generator of our own: the output is
// the same on every platform and standard library for a given seed.
#include <algorithm>
#include <cassert>
#include <cmath>

#include "styles/style.h"

namespace restyle::styles {

namespace {

struct SplitMix64 {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
};

uint64_t hash64(uint64_t x) { return SplitMix64{x}.next(); }

uint8_t toByte(double v) { return static_cast<uint8_t>(std::clamp(std::lround(v * 255.0), 0l, 255l)); }

uint32_t log2u(uint32_t n) {
  uint32_t k = 0;
  while ((1u << (k + 1)) <= n) ++k;
  return k;
}

// ---------------------------------------------------------------------------
// Ramp.

TextureImage ramp(const TextureSpec& spec) {
  assert(spec.colors.size() >= 2 && spec.size >= 2);
  TextureImage img;
  img.width = spec.size;
  img.height = 1;
  std::vector<uint8_t>& t = img.levels.emplace_back(size_t(spec.size) * 4);
  const size_t n = spec.colors.size();
  for (uint32_t i = 0; i < spec.size; ++i) {
    std::array<double, 4> c;
    if (spec.nearest) {
      // Bands of equal width, one per colour (a toon ramp).
      const auto& k = spec.colors[std::min(n - 1, size_t(i) * n / spec.size)];
      c = {k[0], k[1], k[2], k[3]};
    } else {
      // A gradient through the colours at evenly spaced stops, the first at
      // texel 0 and the last at the last texel.
      const double x = double(i) / (spec.size - 1) * double(n - 1);
      const size_t k = std::min(n - 2, size_t(x));
      const double f = x - double(k);
      for (int j = 0; j < 4; ++j) c[j] = spec.colors[k][j] * (1 - f) + spec.colors[k + 1][j] * f;
    }
    for (int j = 0; j < 4; ++j) t[i * 4 + j] = toByte(c[j]);
  }
  return img;
}

// ---------------------------------------------------------------------------
// Tonal art map.

// A stroke in texture space ([0, 1)^2, wrapping): start, direction, length,
// pressure.
struct Stroke {
  double x, y, dx, dy, length, pressure;
};

// Darkness images (0 white .. 1 black) of one tone, one per stroked level.
struct Level {
  uint32_t res;
  double width;  // stroke width in texels at this level
  std::vector<float> dark;
  double sum = 0;
  double mean() const { return sum / (double(res) * res); }
};

// Stroke width in texels: 1 at the 16x16 level, growing to 2 at 256x256 and
// finer (Praun et al. draw every level with the same pixel width; a little
// more at fine levels keeps strokes from looking hairline there).
double strokeWidth(uint32_t res) { return std::clamp(1.0 + 0.25 * std::log2(res / 16.0), 1.0, 2.0); }

constexpr uint32_t kMinStrokeRes = 16;

// Visits the texels a stroke covers at one level with its coverage times
// pressure (0..1]. Coordinates wrap, so strokes continue across the borders
// and the image tiles; a stroke is shorter than the smallest stroked level
// (0.55 * 16 texels), so it never covers a texel twice.
template <typename F>
void rasterize(const Stroke& s, const Level& lv, F&& visit) {
  const double r = lv.res, hw = lv.width * 0.5;
  const double ax = s.x * r, ay = s.y * r;
  const double len = s.length * r;
  const int res = int(lv.res);
  // Walk the major axis; across it only the texels within reach of the
  // line (strokes are nearly axis-aligned, so their bounding box is mostly
  // empty).
  const bool steep = std::fabs(s.dy) > std::fabs(s.dx);
  const double du = steep ? s.dy : s.dx, dv = steep ? s.dx : s.dy;  // along the major, minor axis
  const double au = steep ? ay : ax, av = steep ? ax : ay;
  const double bu = au + du * len;
  const double reach = hw + 1.0 + std::fabs(dv / du);
  const int u0 = int(std::floor(std::min(au, bu) - hw - 1)), u1 = int(std::ceil(std::max(au, bu) + hw + 1));
  for (int u = u0; u <= u1; ++u) {
    const double cu = u + 0.5;
    // The line's minor coordinate at this column, clamped to the segment.
    const double t = std::clamp((cu - au) / (du * len), 0.0, 1.0);
    const double cv = av + dv * len * t;
    const int v0 = int(std::floor(cv - reach)), v1 = int(std::ceil(cv + reach));
    for (int v = v0; v <= v1; ++v) {
      const double px = (steep ? v : u) + 0.5 - ax, py = (steep ? u : v) + 0.5 - ay;
      const double along = std::clamp((px * s.dx + py * s.dy) / len, 0.0, 1.0);
      const double ex = px - s.dx * len * along, ey = py - s.dy * len * along;
      const double d2 = ex * ex + ey * ey;
      if (d2 >= (hw + 0.5) * (hw + 0.5)) continue;
      const double cover = std::min(1.0, hw + 0.5 - std::sqrt(d2));
      // Lighter at the ends, as a pencil lifts.
      const double taper = 0.5 + 0.5 * std::min(1.0, 4.0 * std::min(along, 1.0 - along));
      const int x = steep ? v : u, y = steep ? u : v;
      const int wx = ((x % res) + res) % res, wy = ((y % res) + res) % res;
      visit(size_t(wy) * lv.res + size_t(wx), cover * taper * s.pressure);
    }
  }
}

double addedDarkness(const Stroke& s, const Level& lv) {
  double added = 0;
  rasterize(s, lv, [&](size_t i, double a) { added += (1.0 - lv.dark[i]) * a; });
  return added / (double(lv.res) * lv.res);
}

void draw(const Stroke& s, Level& lv) {
  rasterize(s, lv, [&](size_t i, double a) {
    const double before = lv.dark[i];
    const double after = 1.0 - (1.0 - before) * (1.0 - a);
    lv.dark[i] = float(after);
    lv.sum += after - before;
  });
}

// The target darkness of tone t of n: from almost white to nearly black.
double toneTarget(uint32_t t, uint32_t n) { return 0.06 + (0.78 - 0.06) * double(t) / double(n - 1); }

TextureImage toneArtMap(const TextureSpec& spec) {
  assert(spec.size >= kMinStrokeRes && (spec.size & (spec.size - 1)) == 0 && spec.tones >= 2);
  const uint32_t n = spec.size, tones = spec.tones;
  const uint32_t level_count = log2u(n) + 1;
  const uint32_t stroked = log2u(n) - log2u(kMinStrokeRes) + 1;  // levels 0 .. stroked-1 get strokes

  std::vector<Level> lv(stroked);
  for (uint32_t l = 0; l < stroked; ++l) {
    lv[l].res = n >> l;
    lv[l].width = strokeWidth(lv[l].res);
    lv[l].dark.assign(size_t(lv[l].res) * lv[l].res, 0.0f);
  }

  TextureImage img;
  img.width = img.height = n;
  img.layers = tones;
  img.array = true;
  img.levels.resize(level_count);
  for (uint32_t l = 0; l < level_count; ++l) img.levels[l].resize(size_t(n >> l) * (n >> l) * 4 * tones);

  SplitMix64 rng{hash64(spec.seed ^ 0x7a3d5c1e9b2f4a68ull)};
  constexpr int kCandidates = 8;
  constexpr double kJitter = 0.07;  // radians of slant around the hatching direction

  for (uint32_t t = 0; t < tones; ++t) {
    const double target = toneTarget(t, tones);
    const bool cross = t >= tones / 2;  // the darker half adds perpendicular strokes
    for (uint32_t l = stroked; l-- > 0;) {
      // A guard against a level that cannot darken further; never reached
      // with targets below 0.8.
      for (int guard = 0; guard < 1000000 && lv[l].mean() < target; ++guard) {
        Stroke best{};
        double best_added = -1;
        for (int c = 0; c < kCandidates; ++c) {
          const bool vertical = cross && rng.uniform() < 2.0 / 3.0;
          const double angle = (vertical ? M_PI / 2 : 0.0) + rng.uniform(-kJitter, kJitter);
          Stroke s{rng.uniform(),   rng.uniform(),          std::cos(angle),
                   std::sin(angle), rng.uniform(0.3, 0.55), rng.uniform(0.7, 1.0)};
          const double added = addedDarkness(s, lv[l]);
          if (added > best_added) best = s, best_added = added;
        }
        // Stop short rather than overshoot by more than the shortfall.
        const double before = lv[l].mean();
        if (best_added <= 0 || before + best_added - target > target - before) break;
        for (uint32_t k = 0; k <= l; ++k) draw(best, lv[k]);
      }
    }

    // Snapshot tone t: stroked levels as drawn, smaller ones box-filtered.
    std::vector<float> prev;
    for (uint32_t l = 0; l < level_count; ++l) {
      const uint32_t r = n >> l;
      std::vector<float> cur;
      if (l < stroked) {
        cur = lv[l].dark;
      } else {
        cur.resize(size_t(r) * r);
        const uint32_t pr = r * 2;
        for (uint32_t y = 0; y < r; ++y)
          for (uint32_t x = 0; x < r; ++x)
            cur[size_t(y) * r + x] =
                0.25f * (prev[size_t(2 * y) * pr + 2 * x] + prev[size_t(2 * y) * pr + 2 * x + 1] +
                         prev[size_t(2 * y + 1) * pr + 2 * x] + prev[size_t(2 * y + 1) * pr + 2 * x + 1]);
      }
      uint8_t* out = img.levels[l].data() + size_t(t) * r * r * 4;
      for (size_t i = 0; i < cur.size(); ++i) {
        const uint8_t v = toByte(1.0 - cur[i]);
        out[i * 4 + 0] = out[i * 4 + 1] = out[i * 4 + 2] = v;
        out[i * 4 + 3] = 255;
      }
      prev = std::move(cur);
    }
  }
  return img;
}

// ---------------------------------------------------------------------------
// Paper grain.

// Value noise on a period x period lattice (so it tiles), smoothly
// interpolated, in [-1, 1].
double valueNoise(double u, double v, uint32_t period, uint64_t salt) {
  auto lattice = [&](int64_t i, int64_t j) {
    const uint64_t x = uint64_t((i % period + period) % period), y = uint64_t((j % period + period) % period);
    return double(hash64(salt ^ ((x << 32) | y)) >> 11) * 0x1.0p-52 - 1.0;
  };
  const double fu = std::floor(u), fv = std::floor(v);
  const int64_t i = int64_t(fu), j = int64_t(fv);
  auto smooth = [](double f) { return f * f * f * (f * (f * 6 - 15) + 10); };
  const double a = smooth(u - fu), b = smooth(v - fv);
  const double top = lattice(i, j) * (1 - a) + lattice(i + 1, j) * a;
  const double bottom = lattice(i, j + 1) * (1 - a) + lattice(i + 1, j + 1) * a;
  return top * (1 - b) + bottom * b;
}

TextureImage paper(const TextureSpec& spec) {
  const uint32_t n = spec.size;
  std::vector<double> f(size_t(n) * n, 0.0);
  const uint64_t seed = hash64(spec.seed ^ 0x51ed27a9c3b4f0d2ull);
  // fBm from 4 cells across to one cell per texel; fine octaves weigh a
  // little more than in classic fBm, for the grain of paper.
  double amplitude = 1.0;
  for (uint32_t period = 4, octave = 0; period <= n; period *= 2, ++octave, amplitude *= 0.7) {
    const uint64_t salt = hash64(seed + octave);
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x)
        f[size_t(y) * n + x] += amplitude * valueNoise((x + 0.5) * period / n, (y + 0.5) * period / n, period, salt);
  }
  double mean = 0, peak = 0;
  for (double v : f) mean += v;
  mean /= double(f.size());
  for (double v : f) peak = std::max(peak, std::fabs(v - mean));
  if (peak == 0) peak = 1;

  TextureImage img;
  img.width = img.height = n;
  std::vector<uint8_t>& out = img.levels.emplace_back(size_t(n) * n * 4);
  for (size_t i = 0; i < f.size(); ++i) {
    const uint8_t g = toByte(0.9 + 0.1 * spec.strength * (f[i] - mean) / peak);
    out[i * 4 + 0] = out[i * 4 + 1] = out[i * 4 + 2] = g;
    out[i * 4 + 3] = 255;
  }
  return img;
}

}  // namespace

TextureImage generateTexture(const TextureSpec& spec) {
  switch (spec.kind) {
    case TextureKind::Ramp:
      return ramp(spec);
    case TextureKind::ToneArtMap:
      return toneArtMap(spec);
    case TextureKind::Paper:
      return paper(spec);
  }
  return {};
}

}  // namespace restyle::styles
