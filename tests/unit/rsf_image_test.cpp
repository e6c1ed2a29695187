// The program's own image in a .rsf frame (scene/rsf_image.h, its chunk in
// scene/rsf_chunks.h): exact round trips through the writer, the chunk's
// bytes, version 3 files loading with no image, refusal of damaged chunks.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "scene/rsf.h"

namespace restyle::scene {
namespace {

namespace fs = std::filesystem;

// A 3x2 image whose every byte differs: pixel i is (10i, 10i+1, 10i+2, 10i+3).
FrameImage sampleImage() {
  FrameImage im;
  im.width = 3;
  im.height = 2;
  for (uint8_t i = 0; i < 6; ++i)
    for (uint8_t c = 0; c < 4; ++c) im.rgba.push_back(uint8_t(10 * i + c));
  return im;
}

Stream sampleStream(uint64_t frame) {
  Stream s;
  s.frame = frame;
  s.context = 1;
  s.end = FrameEnd::Finish;
  s.cleared = true;
  s.clear_color = {0.86f, 0.89f, 0.93f, 1.0f};
  return s;
}

// A whole capture in memory: frame 0 with the sample image, frame 1 without.
std::vector<uint8_t> captureWithImage(uint32_t version = kRsfVersion) {
  std::vector<uint8_t> out = {'R', 'E', 'S', 'T', 'Y', 'L', 'E', 0x1a};
  const uint32_t n = 2;
  out.insert(out.end(), reinterpret_cast<const uint8_t*>(&version), reinterpret_cast<const uint8_t*>(&version) + 4);
  out.insert(out.end(), reinterpret_cast<const uint8_t*>(&n), reinterpret_cast<const uint8_t*>(&n) + 4);
  FrameExtras with;
  with.image = sampleImage();
  serializeStream(sampleStream(7), out, version, &with);
  serializeStream(sampleStream(8), out, version, nullptr);
  return out;
}

constexpr size_t kFileHeader = 16, kFrameHeader = 108;
// Where frame 0's chunk list starts: it has no batches, arrays nor textures (their count, 8 bytes).
constexpr size_t kChunks0 = kFileHeader + kFrameHeader + 8;

template <class T>
T peek(const std::vector<uint8_t>& b, size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}
template <class T>
void poke(std::vector<uint8_t>& b, size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);
}

std::string refusal(const std::vector<uint8_t>& bytes) {
  std::vector<Stream> frames;
  std::vector<FrameExtras> extras;
  std::string error;
  EXPECT_FALSE(parseCapture(bytes.data(), bytes.size(), frames, error, &extras)) << "accepted";
  EXPECT_TRUE(frames.empty());
  EXPECT_TRUE(extras.empty());
  return error;
}

TEST(RsfImage, RoundTripsThroughTheWriter) {
  const fs::path path = fs::temp_directory_path() / ("restyle-rsf-image-" + std::to_string(::getpid()) + ".rsf");
  CaptureWriter w;
  std::string error;
  ASSERT_TRUE(w.open(path.string(), error)) << error;
  FrameExtras with;
  with.image = sampleImage();
  ASSERT_TRUE(w.append(sampleStream(7), error, &with)) << error;
  ASSERT_TRUE(w.append(sampleStream(8), error)) << error;
  ASSERT_TRUE(w.finish(error)) << error;

  std::vector<Stream> frames;
  std::vector<FrameExtras> extras;
  ASSERT_TRUE(loadCapture(path.string(), frames, error, &extras)) << error;
  ASSERT_EQ(frames.size(), 2u);
  ASSERT_EQ(extras.size(), 2u);
  EXPECT_EQ(frames[0].frame, 7u);
  EXPECT_EQ(extras[0].image.width, 3u);
  EXPECT_EQ(extras[0].image.height, 2u);
  EXPECT_EQ(extras[0].image.rgba, sampleImage().rgba);
  EXPECT_TRUE(extras[1].image.empty()) << "frame 1 was written without an image";
  // Readers that do not ask for the chunks get the same frames.
  std::vector<Stream> plain;
  ASSERT_TRUE(loadCapture(path.string(), plain, error)) << error;
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_EQ(plain[1].frame, 8u);
  // The writer's bytes are those serializeStream gives.
  std::vector<uint8_t> file(fs::file_size(path));
  std::FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(std::fread(file.data(), 1, file.size(), f), file.size());
  std::fclose(f);
  EXPECT_EQ(file, captureWithImage());
  fs::remove(path);
}

TEST(RsfImage, ChunkLayout) {
  const std::vector<uint8_t> b = captureWithImage();
  EXPECT_EQ(peek<uint32_t>(b, 8), 4u);
  EXPECT_EQ(peek<uint32_t>(b, kChunks0), 1u);  // one chunk
  EXPECT_EQ(std::memcmp(b.data() + kChunks0 + 4, "IMAG", 4), 0);
  EXPECT_EQ(peek<uint32_t>(b, kChunks0 + 8), 0u);          // reserved
  EXPECT_EQ(peek<uint64_t>(b, kChunks0 + 12), 12u + 24u);  // payload: width, height, format, 3x2 RGBA
  EXPECT_EQ(peek<uint32_t>(b, kChunks0 + 20), 3u);
  EXPECT_EQ(peek<uint32_t>(b, kChunks0 + 24), 2u);
  EXPECT_EQ(peek<uint32_t>(b, kChunks0 + 28), kImageFormatRgba8);
  const std::vector<uint8_t> pixels(b.begin() + kChunks0 + 32, b.begin() + kChunks0 + 56);
  EXPECT_EQ(pixels, sampleImage().rgba) << "top row first, as given";
  const size_t frame1 = kChunks0 + 56;
  EXPECT_EQ(std::memcmp(b.data() + frame1, "FRAM", 4), 0);
  EXPECT_EQ(peek<uint32_t>(b, frame1 + kFrameHeader), 0u) << "frame 1: no chunks";
  EXPECT_EQ(b.size(), frame1 + kFrameHeader + 8 + 4);  // frame 1: no textures, no chunks
}

TEST(RsfImage, Version3FilesLoadWithNoImage) {
  const std::vector<uint8_t> v3 = captureWithImage(3);
  EXPECT_EQ(v3.size(), kFileHeader + 2 * kFrameHeader) << "no chunk lists before version 4";
  std::vector<Stream> frames;
  std::vector<FrameExtras> extras;
  std::string error;
  ASSERT_TRUE(parseCapture(v3.data(), v3.size(), frames, error, &extras)) << error;
  ASSERT_EQ(extras.size(), 2u);
  EXPECT_TRUE(extras[0].empty());
  EXPECT_TRUE(extras[1].empty());
  EXPECT_EQ(frames[1].frame, 8u);
}

TEST(RsfImage, EveryTruncationIsRefused) {
  const std::vector<uint8_t> good = captureWithImage();
  for (size_t n = 0; n < good.size(); ++n) {
    SCOPED_TRACE("prefix of " + std::to_string(n) + " bytes");
    EXPECT_FALSE(refusal(std::vector<uint8_t>(good.begin(), good.begin() + n)).empty());
  }
}

TEST(RsfImage, DamagedChunksAreRefused) {
  const std::vector<uint8_t> good = captureWithImage();
  auto with = [&](size_t at, auto value) {
    std::vector<uint8_t> b = good;
    poke(b, at, value);
    return refusal(b);
  };
  const std::string c0 = "frame 0 (byte 16): chunk 0 \"IMAG\": ";
  EXPECT_EQ(with(kChunks0 + 20, uint32_t(0)), c0 + "image size 0x2 out of range");
  EXPECT_EQ(with(kChunks0 + 24, uint32_t(16385)), c0 + "image size 3x16385 out of range");
  EXPECT_EQ(with(kChunks0 + 28, uint32_t(2)), c0 + "unknown image format 2");
  EXPECT_EQ(with(kChunks0 + 20, uint32_t(4)), c0 + "image chunk of 36 bytes for a 4x2 image");
  EXPECT_EQ(with(kChunks0 + 8, uint32_t(1)), c0 + "reserved word not 0");
  EXPECT_EQ(with(kChunks0 + 4, uint32_t(0x58585858)), "frame 0 (byte 16): chunk 0 \"XXXX\": unknown chunk");
  // A payload size past the file is refused before anything is read or allocated.
  EXPECT_EQ(with(kChunks0 + 12, ~uint64_t(0)),
            c0 + "payload of " + std::to_string(~uint64_t(0)) + " bytes larger than the file");
  // A chunk count above the chunks there: the next frame's bytes are no chunk.
  EXPECT_NE(with(kChunks0, uint32_t(2)).find("chunk 1"), std::string::npos);
  // The same chunk twice.
  std::vector<uint8_t> twice(good.begin(), good.begin() + kChunks0 + 56);
  twice.insert(twice.end(), good.begin() + kChunks0 + 4, good.begin() + kChunks0 + 56);
  twice.insert(twice.end(), good.begin() + kChunks0 + 56, good.end());
  poke(twice, kChunks0, uint32_t(2));
  EXPECT_EQ(refusal(twice), "frame 0 (byte 16): chunk 1 \"IMAG\": repeated or misordered chunk");
}

}  // namespace
}  // namespace restyle::scene
