// Generated textures: sizes and mip chains, determinism, ramp colours, the
// tonal art map's tone per level and nesting (Praun et al. 2001), and paper
// grain that tiles.
#include <gtest/gtest.h>

#include <cmath>

#include "styles/style.h"

namespace restyle::styles {
namespace {

TextureSpec tamSpec(uint32_t size = 256, uint32_t tones = 6, uint32_t seed = 7) {
  TextureSpec s;
  s.kind = TextureKind::ToneArtMap;
  s.size = size;
  s.tones = tones;
  s.seed = seed;
  return s;
}

// Mean darkness (0 white .. 1 black) of one layer of one level.
double darkness(const TextureImage& img, uint32_t level, uint32_t layer) {
  const uint32_t w = std::max(1u, img.width >> level), h = std::max(1u, img.height >> level);
  const uint8_t* p = img.levels[level].data() + size_t(layer) * w * h * 4;
  double sum = 0;
  for (size_t i = 0; i < size_t(w) * h; ++i) sum += 1.0 - p[i * 4] / 255.0;
  return sum / (double(w) * h);
}

TEST(RampTest, SizeAndExactEndColours) {
  TextureSpec s;
  s.kind = TextureKind::Ramp;
  s.colors = {{0.2f, 0.4f, 0.6f, 1.0f}, {1.0f, 0.5f, 0.0f, 0.5f}, {1, 1, 1, 1}};
  s.size = 64;
  for (bool nearest : {true, false}) {
    s.nearest = nearest;
    const TextureImage img = generateTexture(s);
    EXPECT_EQ(img.width, 64u);
    EXPECT_EQ(img.height, 1u);
    EXPECT_EQ(img.layers, 1u);
    EXPECT_FALSE(img.array);
    ASSERT_EQ(img.levels.size(), 1u);
    ASSERT_EQ(img.levels[0].size(), 64u * 4);
    const uint8_t* t = img.levels[0].data();
    EXPECT_EQ(std::vector<uint8_t>(t, t + 4), (std::vector<uint8_t>{51, 102, 153, 255}));
    EXPECT_EQ(std::vector<uint8_t>(t + 63 * 4, t + 64 * 4), (std::vector<uint8_t>{255, 255, 255, 255}));
  }
}

TEST(RampTest, NearestIsBandsLinearIsAGradient) {
  TextureSpec s;
  s.kind = TextureKind::Ramp;
  s.colors = {{0, 0, 0, 1}, {0.5f, 0.5f, 0.5f, 1}, {1, 1, 1, 1}};
  s.size = 16;
  s.nearest = true;
  TextureImage img = generateTexture(s);
  // Three bands of (nearly) equal width: texels 0-5, 6-10, 11-15.
  std::vector<int> red;
  for (int i = 0; i < 16; ++i) red.push_back(img.levels[0][i * 4]);
  EXPECT_EQ(red, (std::vector<int>{0, 0, 0, 0, 0, 0, 128, 128, 128, 128, 128, 255, 255, 255, 255, 255}));
  s.nearest = false;
  img = generateTexture(s);
  for (int i = 1; i < 16; ++i) {
    EXPECT_GT(img.levels[0][i * 4], img.levels[0][(i - 1) * 4]);
    EXPECT_NEAR(img.levels[0][i * 4], 255.0 * i / 15, 0.51);
  }
}

TEST(TamTest, LayersAndFullMipChain) {
  const TextureImage img = generateTexture(tamSpec(64, 4));
  EXPECT_EQ(img.width, 64u);
  EXPECT_EQ(img.height, 64u);
  EXPECT_EQ(img.layers, 4u);
  EXPECT_TRUE(img.array);
  ASSERT_EQ(img.levels.size(), 7u);  // 64 .. 1
  for (uint32_t l = 0; l < 7; ++l) {
    const size_t r = 64u >> l;
    ASSERT_EQ(img.levels[l].size(), r * r * 4 * 4);
    for (size_t i = 3; i < img.levels[l].size(); i += 4) ASSERT_EQ(img.levels[l][i], 255);
  }
  const TextureImage small = generateTexture(tamSpec(16, 2));
  EXPECT_EQ(small.levels.size(), 5u);
}

TEST(TamTest, DeterministicForASeed) {
  const TextureImage a = generateTexture(tamSpec(128, 6, 7));
  const TextureImage b = generateTexture(tamSpec(128, 6, 7));
  const TextureImage c = generateTexture(tamSpec(128, 6, 8));
  EXPECT_EQ(a.levels, b.levels);
  EXPECT_NE(a.levels[0], c.levels[0]);
}

TEST(TamTest, ToneDarkensWithEachLayerAndHoldsAcrossLevels) {
  for (uint32_t size : {64u, 256u}) {
    const TextureImage img = generateTexture(tamSpec(size, 6));
    const uint32_t levels = uint32_t(img.levels.size());
    for (uint32_t l = 0; l < levels; ++l)
      for (uint32_t t = 1; t < 6; ++t)
        EXPECT_GT(darkness(img, l, t), darkness(img, l, t - 1) + 0.05) << "size " << size << " level " << l;
    for (uint32_t t = 0; t < 6; ++t) {
      const double d0 = darkness(img, 0, t);
      for (uint32_t l = 1; l + 2 < levels; ++l)
        EXPECT_NEAR(darkness(img, l, t), d0, 0.025) << "size " << size << " tone " << t << " level " << l;
    }
    // Lightest almost white, darkest dark.
    EXPECT_LT(darkness(img, 0, 0), 0.1);
    EXPECT_GT(darkness(img, 0, 5), 0.7);
  }
}

TEST(TamTest, EachToneContainsTheLighterTonesStrokes) {
  const TextureImage img = generateTexture(tamSpec(128, 6));
  const size_t texels = 128 * 128;
  for (uint32_t t = 0; t + 1 < 6; ++t) {
    const uint8_t* lighter = img.levels[0].data() + t * texels * 4;
    const uint8_t* darker = img.levels[0].data() + (t + 1) * texels * 4;
    size_t dark = 0, kept = 0;
    for (size_t i = 0; i < texels; ++i) {
      if (lighter[i * 4] >= 192) continue;
      ++dark;
      kept += darker[i * 4] <= lighter[i * 4];
    }
    EXPECT_GT(dark, 0u);
    EXPECT_EQ(kept, dark) << "tone " << t;
  }
}

TEST(TamTest, DarkerTonesAreCrossHatched) {
  // Light tones: strokes run along x, so rows vary little compared with
  // columns; dark tones add strokes along y and even out the two.
  const TextureImage img = generateTexture(tamSpec(128, 6));
  auto anisotropy = [&](uint32_t t) {
    const uint8_t* p = img.levels[0].data() + size_t(t) * 128 * 128 * 4;
    double along_x = 0, along_y = 0;
    for (int y = 0; y < 128; ++y)
      for (int x = 0; x < 128; ++x) {
        along_x += std::abs(p[(y * 128 + x) * 4] - p[(y * 128 + (x + 1) % 128) * 4]);
        along_y += std::abs(p[(y * 128 + x) * 4] - p[(((y + 1) % 128) * 128 + x) * 4]);
      }
    return along_y / along_x;
  };
  EXPECT_GT(anisotropy(1), 4.0);
  EXPECT_LT(anisotropy(5), 1.6);
}

TEST(TamTest, Tiles) {
  // Strokes wrap around, so the step from the last column to the first is
  // like any step between neighbouring columns: over a few seeds its rank
  // among the 64 column steps averages near the middle (a seam would put it
  // near the top), and the same for rows.
  for (uint32_t tone : {0u, 2u, 5u}) {
    double rank_x = 0, rank_y = 0;
    for (uint32_t seed = 1; seed <= 10; ++seed) {
      const TextureImage img = generateTexture(tamSpec(64, 6, seed));
      const uint8_t* p = img.levels[0].data() + size_t(tone) * 64 * 64 * 4;
      auto at = [&](int x, int y) { return int(p[((y % 64) * 64 + x % 64) * 4]); };
      std::vector<int> cols(64), rows(64);
      for (int i = 0; i < 64; ++i)
        for (int j = 0; j < 64; ++j) {
          cols[i] += std::abs(at(i, j) - at(i + 1, j));
          rows[i] += std::abs(at(j, i) - at(j, i + 1));
        }
      for (int i = 0; i < 63; ++i) {  // mid-ranks: light tones have many equal (blank) rows
        rank_x += (cols[i] < cols[63]) + 0.5 * (cols[i] == cols[63]);
        rank_y += (rows[i] < rows[63]) + 0.5 * (rows[i] == rows[63]);
      }
    }
    EXPECT_NEAR(rank_x / 10, 31.5, 14) << "tone " << tone;
    EXPECT_NEAR(rank_y / 10, 31.5, 14) << "tone " << tone;
  }
}

TextureSpec paperSpec(uint32_t size = 256, uint32_t seed = 3, float strength = 0.5f) {
  TextureSpec s;
  s.kind = TextureKind::Paper;
  s.size = size;
  s.seed = seed;
  s.strength = strength;
  return s;
}

struct Stats {
  double mean = 0, sd = 0;
};
Stats stats(const TextureImage& img) {
  Stats s;
  const auto& p = img.levels[0];
  const size_t n = p.size() / 4;
  for (size_t i = 0; i < n; ++i) s.mean += p[i * 4] / 255.0;
  s.mean /= double(n);
  for (size_t i = 0; i < n; ++i) s.sd += std::pow(p[i * 4] / 255.0 - s.mean, 2);
  s.sd = std::sqrt(s.sd / double(n));
  return s;
}

TEST(PaperTest, GreyAroundPointNineWithStrengthAsContrast) {
  const TextureImage img = generateTexture(paperSpec());
  EXPECT_EQ(img.width, 256u);
  EXPECT_EQ(img.height, 256u);
  EXPECT_FALSE(img.array);
  ASSERT_EQ(img.levels.size(), 1u);
  ASSERT_EQ(img.levels[0].size(), 256u * 256 * 4);
  for (size_t i = 0; i < img.levels[0].size(); i += 4) {
    ASSERT_EQ(img.levels[0][i], img.levels[0][i + 1]);
    ASSERT_EQ(img.levels[0][i], img.levels[0][i + 2]);
    ASSERT_EQ(img.levels[0][i + 3], 255);
  }
  const Stats half = stats(img), full = stats(generateTexture(paperSpec(256, 3, 1.0f)));
  const Stats none = stats(generateTexture(paperSpec(256, 3, 0.0f)));
  EXPECT_NEAR(half.mean, 0.9, 0.01);
  EXPECT_NEAR(full.mean, 0.9, 0.01);
  EXPECT_LT(none.sd, 1e-9);
  EXPECT_GT(half.sd, 0.005);
  EXPECT_NEAR(full.sd / half.sd, 2.0, 0.2);
}

TEST(PaperTest, DeterministicForASeed) {
  EXPECT_EQ(generateTexture(paperSpec()).levels, generateTexture(paperSpec()).levels);
  EXPECT_NE(generateTexture(paperSpec(256, 3)).levels, generateTexture(paperSpec(256, 4)).levels);
}

TEST(PaperTest, Tiles) {
  // Opposite borders continue each other: the step from the last column to
  // the first (and last row to first) is like a step inside, and far
  // smaller than between unrelated columns.
  const TextureImage img = generateTexture(paperSpec(128, 5, 1.0f));
  const uint8_t* p = img.levels[0].data();
  auto at = [&](int x, int y) { return double(p[(y * 128 + x) * 4]); };
  double inner_x = 0, border_x = 0, inner_y = 0, border_y = 0, far = 0;
  for (int i = 0; i < 128; ++i) {
    for (int j = 0; j + 1 < 128; ++j) {
      inner_x += std::abs(at(j, i) - at(j + 1, i));
      inner_y += std::abs(at(i, j) - at(i, j + 1));
    }
    border_x += std::abs(at(127, i) - at(0, i));
    border_y += std::abs(at(i, 127) - at(i, 0));
    far += std::abs(at(0, i) - at(64, i));
  }
  inner_x /= 127;
  inner_y /= 127;
  EXPECT_LT(border_x, inner_x * 1.5);
  EXPECT_LT(border_y, inner_y * 1.5);
  EXPECT_GT(far, border_x * 1.5);
}

}  // namespace
}  // namespace restyle::styles
