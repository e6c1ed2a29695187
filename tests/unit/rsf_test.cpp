// Tests of the .rsf capture format (scene/rsf.h): exact round trips of
// hand-built Streams, refusal of damaged or truncated files, version 1 files
// (no clear colour) still read, and the writer's atomic rename.
#include "scene/rsf.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <new>
#include <string>
#include <vector>

// Records the largest single allocation made while armed, so that the
// huge-count tests can check the loader never asks for gigabytes. A plain
// pass-through to malloc/free otherwise.
namespace {
std::atomic<bool> g_track_allocs{false};
std::atomic<size_t> g_largest_alloc{0};
}  // namespace

// Out of line, so that the compiler does not pair an inlined malloc with an
// inlined free across new/delete and warn of a mismatch.
[[gnu::noinline]] void* operator new(std::size_t n) {
  if (g_track_allocs.load(std::memory_order_relaxed)) {
    size_t cur = g_largest_alloc.load(std::memory_order_relaxed);
    while (n > cur && !g_largest_alloc.compare_exchange_weak(cur, n)) {
    }
  }
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace restyle::scene {
namespace {

namespace fs = std::filesystem;

// Sizes of the pieces of the file, as rsf.h describes the layout.
constexpr size_t kFileHeader = 16;    // magic, version, frame count
constexpr size_t kFrameHeader = 108;  // tag, frame, context, end, clear colour (4 f32), cleared, not captured, 5 counts
constexpr size_t kFrameHeaderV2 = 80; // tag, frame, context, end, clear colour (4 f32), cleared, 5 counts
constexpr size_t kFrameHeaderV1 = 60; // tag, frame, context, end, 5 counts
constexpr size_t kBatchBytes = 52;    // prim, kind, pad[6], 3 u32, 2 u64, 4 u32
constexpr size_t kTransformBytes = sizeof(Transform);
constexpr size_t kStateBytes = sizeof(RenderState);
// Offsets inside a frame header.
constexpr size_t kFEnd = 16, kFClearColor = 20, kFCleared = 36;
constexpr size_t kFNotCaptured = 40;  // 5 u32 draws by reason, u64 vertices
constexpr size_t kFCounts = 68, kFCountsV2 = 40, kFCountsV1 = 20;  // batches, transforms, states, floats, indices (u64 each)

static_assert(kRsfVersion == 4, "these tests describe version 4 as the one written");
constexpr size_t kNoChunks = 4;  // from version 4: a frame's chunk count, 0

// A frame without textures or chunks (version 4 adds their counts, 8 and 4 bytes).
size_t frameBytes(const Stream& s, uint32_t version = kRsfVersion) {
  return (version >= 3 ? kFrameHeader : version == 2 ? kFrameHeaderV2 : kFrameHeaderV1) + kBatchBytes * s.batches.size() +
         kTransformBytes * s.transforms.size() + (version >= 4 ? kStateBytes : kRenderStateSizeV3) * s.states.size() +
         4 * s.data.size() + 4 * s.indices.size() + (version >= 4 ? 8 + kNoChunks : 0);
}

// ---------------------------------------------------------------------------
// Sample streams with known values.

Transform transform0() {
  Transform t;
  for (int i = 0; i < 4; ++i) t.modelview[i * 5] = 1.0f;
  // glOrtho(0, 640, 0, 480, -1, 1)
  t.projection = {2.0f / 640, 0, 0, 0, 0, 2.0f / 480, 0, 0, 0, 0, -1, 0, -1, -1, 0, 1};
  t.viewport = {0, 0, 640, 480};
  t.depth_range = {0.0f, 1.0f};
  return t;
}

Transform transform1() {
  Transform t;
  for (int i = 0; i < 16; ++i) t.modelview[i] = float(i) * 0.25f - 1.0f;
  t.modelview[15] = 1.0f;
  // gluPerspective(60, 4/3, 1, 100)
  t.projection = {1.299038f, 0, 0, 0, 0, 1.732051f, 0, 0, 0, 0, -1.020202f, -1, 0, 0, -2.020202f, 0};
  t.viewport = {10, -20, 320, 240};
  t.depth_range = {0.125f, 0.875f};
  return t;
}

RenderState state1() {
  RenderState st;
  st.enables = kEnableLighting | kEnableColorMaterial | kEnableCullFace | kEnableDepthTest | kEnableBlend;
  st.light_enables = 0x5;  // lights 0 and 2
  st.lights[0].ambient = {0.1f, 0.2f, 0.3f, 1.0f};
  st.lights[0].diffuse = {0.9f, 0.8f, 0.7f, 1.0f};
  st.lights[0].position = {1.0f, 2.0f, 3.0f, 0.0f};
  st.lights[2].spot_cutoff = 45.0f;
  st.lights[2].spot_exponent = 8.0f;
  st.lights[2].linear_attenuation = 0.5f;
  st.material[0].shininess = 64.0f;
  st.material[1].emission = {0.25f, 0.0f, 0.0f, 1.0f};
  st.light_model_two_side = 1;
  st.shade_model = 0x1D00;  // GL_FLAT
  st.cull_face_mode = 0x0404;
  st.polygon_mode_back = 0x1B01;
  st.depth_func = 0x0203;
  st.blend_src = 0x0302;
  st.blend_dst = 0x0303;
  st.line_width = 2.5f;
  st.point_size = 4.0f;
  st.texture_enables[0] = 0x2;
  st.texture_enables[3] = 0x9;
  st.texture_2d[0] = 17;
  st.texture_2d[7] = 0xffffffffu;
  return st;
}

// Frame 0: a triangle batch with normals and colours (a quad as two
// triangles), a lines batch (a strip of 2 segments) and a points batch with
// colours; transforms 0 and 1; the default state and state1().
Stream sampleStream() {
  Stream s;
  s.frame = 41;
  s.context = 2;
  s.end = FrameEnd::ReadPixels;
  s.clear_color = {0.86f, 0.89f, 0.93f, 1.0f};  // the demo's background
  s.cleared = true;
  s.not_captured.draws = {412, 0, 3, 7, 0};
  s.not_captured.vertices = 123456;
  s.transforms = {transform0(), transform1()};
  s.states = {RenderState{}, state1()};

  // Triangles: 4 vertices, stride 11 (pos 4, normal 3, color 4).
  const float quad[4][11] = {
      {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1},
      {1, 0, 0, 1, 0, 0, 1, 0, 1, 0, 1},
      {1, 1, 0, 1, 0, 0, 1, 0, 0, 1, 1},
      {0, 1, 0, 1, 0, 0, 1, 1, 1, 1, 0.5f},
  };
  for (const auto& v : quad) s.data.insert(s.data.end(), std::begin(v), std::end(v));
  // Lines: 3 vertices, position only. Includes values that must survive bit-exactly.
  const float line[3][4] = {
      {-0.0f, 1e-38f, 1.17549435e-38f, 1},
      {3.4028235e38f, -3.4028235e38f, 1.4e-45f, 1},
      {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(), 123.456f, 1},
  };
  for (const auto& v : line) s.data.insert(s.data.end(), std::begin(v), std::end(v));
  // Points: 2 vertices, stride 8 (pos 4, color 4); one NaN coordinate.
  const float pts[2][8] = {
      {5, 6, 7, 1, 0.25f, 0.5f, 0.75f, 1},
      {std::numeric_limits<float>::quiet_NaN(), -8, 9, 1, 1, 0, 0, 0},
  };
  for (const auto& v : pts) s.data.insert(s.data.end(), std::begin(v), std::end(v));

  s.indices = {0, 1, 2, 0, 2, 3, /*lines*/ 0, 1, 1, 2, /*points*/ 1, 0};

  Batch tri;
  tri.primitive = Primitive::Triangles;
  tri.attribs = kAttribNormal | kAttribColor;
  tri.vertex_count = 4;
  tri.index_count = 6;
  tri.data_offset = 0;
  tri.index_offset = 0;
  tri.transform = 0;
  tri.state = 1;
  tri.source = {SourceKind::DisplayList, 7, 3};

  Batch lines;
  lines.primitive = Primitive::Lines;
  lines.attribs = 0;
  lines.vertex_count = 3;
  lines.index_count = 4;
  lines.data_offset = 44;
  lines.index_offset = 6;
  lines.transform = 1;
  lines.state = 0;
  lines.source = {SourceKind::BufferObject, 12, 0xfffffffeu};
  lines.eye_space = EyeSpace::Fit;

  Batch points;
  points.primitive = Primitive::Points;
  points.attribs = kAttribColor;
  points.vertex_count = 2;
  points.index_count = 2;
  points.data_offset = 56;
  points.index_offset = 10;
  points.transform = 1;
  points.state = 1;
  points.source = {SourceKind::ClientArray, 0, 0};
  points.eye_space = EyeSpace::Uniform;

  s.batches = {tri, lines, points};
  return s;
}

// Frame 1: an empty frame with large numbers in its header.
Stream emptyStream() {
  Stream s;
  s.frame = 0x123456789abcdefull;
  s.context = 0xfffffff0u;
  s.end = FrameEnd::Exit;
  return s;
}

std::vector<Stream> sampleFrames() { return {sampleStream(), emptyStream()}; }

std::vector<uint8_t> captureBytes(const std::vector<Stream>& frames, uint32_t version = kRsfVersion) {
  uint8_t header[kFileHeader] = {'R', 'E', 'S', 'T', 'Y', 'L', 'E', 0x1a};
  const uint32_t n = uint32_t(frames.size());
  std::memcpy(header + 8, &version, 4);
  std::memcpy(header + 12, &n, 4);
  std::vector<uint8_t> out(header, header + kFileHeader);
  for (const Stream& s : frames) serializeStream(s, out, version);
  return out;
}

// A version 1 file made by hand from a version 3 one (captureBytes(frames, 3)): the version field set
// to 1, each frame header's clear colour, flag and draws not captured (48
// bytes) cut out and the batches' eye space zeroed. Does not use the
// writer's version 1 mode, so it checks it.
std::vector<uint8_t> asVersion1(const std::vector<uint8_t>& v2, const std::vector<Stream>& frames) {
  std::vector<uint8_t> out(v2.begin(), v2.begin() + kFileHeader);
  const uint32_t one = 1;
  std::memcpy(out.data() + 8, &one, 4);
  size_t at = kFileHeader;
  for (const Stream& s : frames) {
    const size_t start = out.size();
    out.insert(out.end(), v2.begin() + at, v2.begin() + at + kFClearColor);
    out.insert(out.end(), v2.begin() + at + kFCounts, v2.begin() + at + frameBytes(s, 3));
    for (size_t b = 0; b < s.batches.size(); ++b) out[start + kFrameHeaderV1 + b * kBatchBytes + 2] = 0;  // eye space
    at += frameBytes(s, 3);
  }
  EXPECT_EQ(at, v2.size());
  return out;
}

// A version 2 file made by hand from a version 3 one (captureBytes(frames, 3)): the version field set
// to 2 and each frame header's draws not captured (28 bytes) cut out.
std::vector<uint8_t> asVersion2(const std::vector<uint8_t>& v3, const std::vector<Stream>& frames) {
  std::vector<uint8_t> out(v3.begin(), v3.begin() + kFileHeader);
  const uint32_t two = 2;
  std::memcpy(out.data() + 8, &two, 4);
  size_t at = kFileHeader;
  for (const Stream& s : frames) {
    const size_t start = out.size();
    out.insert(out.end(), v3.begin() + at, v3.begin() + at + kFNotCaptured);
    out.insert(out.end(), v3.begin() + at + kFCounts, v3.begin() + at + frameBytes(s, 3));
    for (size_t b = 0; b < s.batches.size(); ++b) out[start + kFrameHeaderV2 + b * kBatchBytes + 2] = 0;  // eye space
    at += frameBytes(s, 3);
  }
  EXPECT_EQ(at, v3.size());
  return out;
}

template <class T>
void poke(std::vector<uint8_t>& bytes, size_t at, T v) {
  ASSERT_LE(at + sizeof v, bytes.size());
  std::memcpy(bytes.data() + at, &v, sizeof v);
}
template <class T>
T peek(const std::vector<uint8_t>& bytes, size_t at) {
  T v{};
  std::memcpy(&v, bytes.data() + at, sizeof v);
  return v;
}

// Where things sit in captureBytes(sampleFrames()).
constexpr size_t kFrame0 = kFileHeader;
constexpr size_t kFrame0Batches = kFrame0 + kFrameHeader;
size_t batchField(size_t batch, size_t field_offset) { return kFrame0Batches + batch * kBatchBytes + field_offset; }
// Offsets inside a serialized batch.
constexpr size_t kBEyeSpace = 2;  // the first padding byte, from version 3
constexpr size_t kBPrim = 0, kBKind = 1, kBAttribs = 8, kBVertexCount = 12, kBIndexCount = 16, kBDataOffset = 20,
                 kBIndexOffset = 28, kBTransform = 36, kBState = 40, kBSourceId = 44, kBSourceVersion = 48;
size_t frame0Indices() {
  const Stream s = sampleStream();
  return kFrame0Batches + kBatchBytes * 3 + kTransformBytes * 2 + kStateBytes * 2 + 4 * s.data.size();
}

// ---------------------------------------------------------------------------
// Exact comparison.

void expectSameBits(const std::vector<float>& a, const std::vector<float>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    uint32_t x, y;
    std::memcpy(&x, &a[i], 4);
    std::memcpy(&y, &b[i], 4);
    EXPECT_EQ(x, y) << "float " << i;
  }
}

void expectSameStream(const Stream& want, const Stream& got) {
  EXPECT_EQ(got.frame, want.frame);
  EXPECT_EQ(got.context, want.context);
  EXPECT_EQ(got.end, want.end);
  EXPECT_EQ(got.cleared, want.cleared);
  EXPECT_EQ(got.not_captured, want.not_captured);
  expectSameBits({want.clear_color.begin(), want.clear_color.end()}, {got.clear_color.begin(), got.clear_color.end()});
  ASSERT_EQ(got.batches.size(), want.batches.size());
  for (size_t i = 0; i < want.batches.size(); ++i) {
    SCOPED_TRACE("batch " + std::to_string(i));
    const Batch& w = want.batches[i];
    const Batch& g = got.batches[i];
    EXPECT_EQ(g.primitive, w.primitive);
    EXPECT_EQ(g.attribs, w.attribs);
    EXPECT_EQ(g.eye_space, w.eye_space);
    EXPECT_EQ(g.vertex_count, w.vertex_count);
    EXPECT_EQ(g.index_count, w.index_count);
    EXPECT_EQ(g.data_offset, w.data_offset);
    EXPECT_EQ(g.index_offset, w.index_offset);
    EXPECT_EQ(g.transform, w.transform);
    EXPECT_EQ(g.state, w.state);
    EXPECT_EQ(g.source.kind, w.source.kind);
    EXPECT_EQ(g.source.id, w.source.id);
    EXPECT_EQ(g.source.version, w.source.version);
  }
  ASSERT_EQ(got.transforms.size(), want.transforms.size());
  for (size_t i = 0; i < want.transforms.size(); ++i) {
    EXPECT_TRUE(got.transforms[i] == want.transforms[i]) << "transform " << i;
    EXPECT_EQ(std::memcmp(&got.transforms[i], &want.transforms[i], sizeof(Transform)), 0) << "transform " << i;
  }
  ASSERT_EQ(got.states.size(), want.states.size());
  for (size_t i = 0; i < want.states.size(); ++i) {
    EXPECT_TRUE(got.states[i] == want.states[i]) << "state " << i;
    EXPECT_EQ(std::memcmp(&got.states[i], &want.states[i], sizeof(RenderState)), 0) << "state " << i;
  }
  expectSameBits({want.data.begin(), want.data.end()}, {got.data.begin(), got.data.end()});
  EXPECT_EQ(got.indices, want.indices);
  ASSERT_EQ(got.textures.size(), want.textures.size());
  for (size_t i = 0; i < want.textures.size(); ++i) EXPECT_TRUE(got.textures[i] == want.textures[i]) << "texture " << i;
}

// ---------------------------------------------------------------------------
// Fixture with a private temporary directory.

class RsfFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::path(::testing::TempDir()) / "rsf_test.XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr) << tmpl;
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  static std::vector<uint8_t> readAll(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
  }
  static void writeAll(const std::string& p, const std::vector<uint8_t>& bytes) {
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  }
  fs::path dir_;
};

// ---------------------------------------------------------------------------
// Round trips

TEST_F(RsfFile, SaveLoadRoundTripsEveryField) {
  const std::vector<Stream> frames = sampleFrames();
  ASSERT_EQ(validate(frames[0]), "");
  std::string error;
  ASSERT_TRUE(saveCapture(path("a.rsf"), frames, error)) << error;
  EXPECT_EQ(error, "");

  std::vector<Stream> loaded;
  ASSERT_TRUE(loadCapture(path("a.rsf"), loaded, error)) << error;
  ASSERT_EQ(loaded.size(), 2u);
  expectSameStream(frames[0], loaded[0]);
  expectSameStream(frames[1], loaded[1]);
  EXPECT_TRUE(std::isnan(loaded[0].data[56 + 8]));
  EXPECT_TRUE(std::signbit(loaded[0].data[44]));
}

TEST_F(RsfFile, FileLayout) {
  const std::vector<Stream> frames = sampleFrames();
  std::string error;
  ASSERT_TRUE(saveCapture(path("a.rsf"), frames, error)) << error;
  const std::vector<uint8_t> bytes = readAll(path("a.rsf"));
  ASSERT_EQ(bytes.size(), kFileHeader + frameBytes(frames[0]) + frameBytes(frames[1]));
  EXPECT_EQ(bytes, captureBytes(frames));
  EXPECT_EQ(std::memcmp(bytes.data(), "RESTYLE\x1a", 8), 0);
  EXPECT_EQ(peek<uint32_t>(bytes, 8), kRsfVersion);
  EXPECT_EQ(peek<uint32_t>(bytes, 12), 2u);
  EXPECT_EQ(std::memcmp(bytes.data() + kFrame0, "FRAM", 4), 0);
  EXPECT_EQ(peek<uint64_t>(bytes, kFrame0 + 4), 41u);
  EXPECT_EQ(peek<uint32_t>(bytes, kFrame0 + 12), 2u);
  EXPECT_EQ(peek<uint32_t>(bytes, kFrame0 + kFEnd), uint32_t(FrameEnd::ReadPixels));
  EXPECT_EQ(peek<float>(bytes, kFrame0 + kFClearColor), 0.86f);
  EXPECT_EQ(peek<float>(bytes, kFrame0 + kFClearColor + 4), 0.89f);
  EXPECT_EQ(peek<float>(bytes, kFrame0 + kFClearColor + 8), 0.93f);
  EXPECT_EQ(peek<float>(bytes, kFrame0 + kFClearColor + 12), 1.0f);
  EXPECT_EQ(peek<uint32_t>(bytes, kFrame0 + kFCleared), 1u);
  EXPECT_EQ(peek<uint32_t>(bytes, kFrame0 + kFNotCaptured), 412u);     // draws with GLSL programs
  EXPECT_EQ(peek<uint32_t>(bytes, kFrame0 + kFNotCaptured + 8), 3u);   // ARB vertex programs
  EXPECT_EQ(peek<uint32_t>(bytes, kFrame0 + kFNotCaptured + 12), 7u);  // draw commands
  EXPECT_EQ(peek<uint64_t>(bytes, kFrame0 + kFNotCaptured + 20), 123456u);
  EXPECT_EQ(peek<uint64_t>(bytes, kFrame0 + kFCounts), 3u);        // batches
  EXPECT_EQ(peek<uint64_t>(bytes, kFrame0 + kFCounts + 8), 2u);    // transforms
  EXPECT_EQ(peek<uint64_t>(bytes, kFrame0 + kFCounts + 16), 2u);   // states
  EXPECT_EQ(peek<uint64_t>(bytes, kFrame0 + kFCounts + 24), 72u);  // floats
  EXPECT_EQ(peek<uint64_t>(bytes, kFrame0 + kFCounts + 32), 12u);  // indices
  const size_t frame1 = kFileHeader + frameBytes(frames[0]);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(peek<float>(bytes, frame1 + kFClearColor + 4 * i), 0.0f);
  EXPECT_EQ(peek<uint32_t>(bytes, frame1 + kFCleared), 0u);  // the empty frame was not cleared
  EXPECT_EQ(bytes[batchField(1, kBPrim)], uint8_t(Primitive::Lines));
  EXPECT_EQ(bytes[batchField(1, kBKind)], uint8_t(SourceKind::BufferObject));
  EXPECT_EQ(bytes[batchField(0, kBEyeSpace)], uint8_t(EyeSpace::FixedFunction));
  EXPECT_EQ(bytes[batchField(1, kBEyeSpace)], uint8_t(EyeSpace::Fit));
  EXPECT_EQ(bytes[batchField(2, kBEyeSpace)], uint8_t(EyeSpace::Uniform));
  for (size_t i = 3; i < 8; ++i) EXPECT_EQ(bytes[batchField(1, i)], 0) << "pad byte " << i;
  EXPECT_EQ(peek<uint32_t>(bytes, batchField(0, kBAttribs)), kAttribNormal | kAttribColor);
  EXPECT_EQ(peek<uint32_t>(bytes, batchField(1, kBVertexCount)), 3u);
  EXPECT_EQ(peek<uint32_t>(bytes, batchField(1, kBIndexCount)), 4u);
  EXPECT_EQ(peek<uint64_t>(bytes, batchField(2, kBDataOffset)), 56u);
  EXPECT_EQ(peek<uint64_t>(bytes, batchField(2, kBIndexOffset)), 10u);
  EXPECT_EQ(peek<uint32_t>(bytes, batchField(2, kBTransform)), 1u);
  EXPECT_EQ(peek<uint32_t>(bytes, batchField(0, kBState)), 1u);
  EXPECT_EQ(peek<uint32_t>(bytes, batchField(0, kBSourceId)), 7u);
  EXPECT_EQ(peek<uint32_t>(bytes, batchField(1, kBSourceVersion)), 0xfffffffeu);
  EXPECT_EQ(peek<uint32_t>(bytes, frame0Indices() + 4 * 10), 1u);
}

TEST_F(RsfFile, WriterFrameByFrameMatchesSaveCapture) {
  const std::vector<Stream> frames = sampleFrames();
  std::string error;
  CaptureWriter w;
  EXPECT_FALSE(w.isOpen());
  ASSERT_TRUE(w.open(path("b.rsf"), error)) << error;
  EXPECT_TRUE(w.isOpen());
  for (int rep = 0; rep < 3; ++rep)
    for (const Stream& s : frames) ASSERT_TRUE(w.append(s, error)) << error;
  EXPECT_EQ(w.frames(), 6u);
  ASSERT_TRUE(w.finish(error)) << error;
  EXPECT_FALSE(w.isOpen());

  std::vector<Stream> loaded;
  ASSERT_TRUE(loadCapture(path("b.rsf"), loaded, error)) << error;
  ASSERT_EQ(loaded.size(), 6u);
  for (size_t i = 0; i < 6; ++i) expectSameStream(frames[i % 2], loaded[i]);
  std::vector<Stream> six;
  for (int rep = 0; rep < 3; ++rep) six.insert(six.end(), frames.begin(), frames.end());
  EXPECT_EQ(readAll(path("b.rsf")), captureBytes(six));
}

TEST_F(RsfFile, EmptyCapture) {
  std::string error;
  ASSERT_TRUE(saveCapture(path("empty.rsf"), {}, error)) << error;
  EXPECT_EQ(readAll(path("empty.rsf")).size(), kFileHeader);
  std::vector<Stream> loaded(3);
  ASSERT_TRUE(loadCapture(path("empty.rsf"), loaded, error)) << error;
  EXPECT_TRUE(loaded.empty());
}

TEST(Rsf, ParseCaptureInMemory) {
  const std::vector<Stream> frames = sampleFrames();
  const std::vector<uint8_t> bytes = captureBytes(frames);
  std::vector<Stream> got;
  std::string error;
  ASSERT_TRUE(parseCapture(bytes.data(), bytes.size(), got, error)) << error;
  ASSERT_EQ(got.size(), 2u);
  expectSameStream(frames[0], got[0]);
  expectSameStream(frames[1], got[1]);
  // Serializing what was parsed gives the same bytes again.
  EXPECT_EQ(captureBytes(got), bytes);
}

TEST(Rsf, ParseToleratesNullWhenEmpty) {
  std::vector<Stream> got(1);
  std::string error;
  EXPECT_FALSE(parseCapture(nullptr, 0, got, error));
  EXPECT_FALSE(error.empty());
  EXPECT_TRUE(got.empty());
}

// ---------------------------------------------------------------------------
// Refusals

// Parses bytes from a heap copy of exactly their size, so that a sanitizer
// catches any read past the end; expects refusal and returns the reason.
std::string refusal(const std::vector<uint8_t>& bytes) {
  std::unique_ptr<uint8_t[]> copy(new uint8_t[bytes.size() ? bytes.size() : 1]);
  if (!bytes.empty()) std::memcpy(copy.get(), bytes.data(), bytes.size());
  std::vector<Stream> frames(2);
  std::string error;
  const bool ok = parseCapture(bytes.empty() ? nullptr : copy.get(), bytes.size(), frames, error);
  EXPECT_FALSE(ok);
  EXPECT_TRUE(frames.empty());
  EXPECT_FALSE(error.empty());
  return ok ? std::string() : error;
}

void expectRefused(const std::vector<uint8_t>& bytes, const std::string& reason_part) {
  const std::string why = refusal(bytes);
  EXPECT_NE(why.find(reason_part), std::string::npos) << "reason: " << why;
}

TEST(RsfRefuse, EveryTruncation) {
  const std::vector<uint8_t> bytes = captureBytes(sampleFrames());
  ASSERT_GT(bytes.size(), 3000u);
  for (size_t n = 0; n < bytes.size(); ++n) {
    SCOPED_TRACE("prefix of " + std::to_string(n) + " bytes");
    refusal(std::vector<uint8_t>(bytes.begin(), bytes.begin() + n));
    if (::testing::Test::HasFailure()) break;
  }
}

TEST(RsfRefuse, EveryTruncationOfSingleFrame) {
  // With one frame the last array (indices) ends the file: each missing byte
  // must be noticed there too.
  const std::vector<uint8_t> bytes = captureBytes({sampleStream()});
  for (size_t n = 0; n < bytes.size(); ++n) {
    SCOPED_TRACE("prefix of " + std::to_string(n) + " bytes");
    refusal(std::vector<uint8_t>(bytes.begin(), bytes.begin() + n));
    if (::testing::Test::HasFailure()) break;
  }
}

TEST(RsfRefuse, TruncatedBatchTable) {
  // Cut inside the batch table: the batch count is refused before any batch is read.
  const std::vector<uint8_t> bytes = captureBytes({sampleStream()});
  for (size_t n = kFrame0Batches; n < kFrame0Batches + 3 * kBatchBytes; ++n)
    expectRefused(std::vector<uint8_t>(bytes.begin(), bytes.begin() + n), "batch count 3 larger than the file");
}

TEST_F(RsfFile, TruncatedFileOnDisk) {
  const std::vector<uint8_t> bytes = captureBytes(sampleFrames());
  for (size_t n : {size_t(0), size_t(7), size_t(16), size_t(100), bytes.size() - 1}) {
    writeAll(path("t.rsf"), std::vector<uint8_t>(bytes.begin(), bytes.begin() + n));
    std::vector<Stream> frames;
    std::string error;
    EXPECT_FALSE(loadCapture(path("t.rsf"), frames, error)) << n;
    EXPECT_TRUE(frames.empty());
    EXPECT_EQ(error.rfind(path("t.rsf") + ": ", 0), 0u) << error;
  }
}

TEST_F(RsfFile, MissingFile) {
  std::vector<Stream> frames(1);
  std::string error;
  EXPECT_FALSE(loadCapture(path("nope.rsf"), frames, error));
  EXPECT_TRUE(frames.empty());
  EXPECT_NE(error.find(path("nope.rsf")), std::string::npos) << error;
}

TEST(RsfRefuse, BadMagic) {
  std::vector<uint8_t> bytes = captureBytes(sampleFrames());
  for (size_t i = 0; i < 8; ++i) {
    std::vector<uint8_t> b = bytes;
    b[i] ^= 0x20;
    expectRefused(b, "bad magic");
  }
  expectRefused({'R', 'E', 'S', 'T'}, "bad magic");
  expectRefused({}, "bad magic");
  const std::string text = "P6\n640 480\n255\n................";
  expectRefused(std::vector<uint8_t>(text.begin(), text.end()), "bad magic");
}

TEST(RsfRefuse, WrongVersion) {
  std::vector<uint8_t> bytes = captureBytes(sampleFrames());
  for (uint32_t v : {0u, 5u, 0x01000000u, 0xffffffffu}) {
    poke(bytes, 8, v);
    EXPECT_EQ(refusal(bytes), "unsupported capture version " + std::to_string(v) + " (this restyle reads 1 to 4)");
  }
}

class HugeCounts : public ::testing::Test {
 protected:
  void SetUp() override {
    g_largest_alloc = 0;
    g_track_allocs = true;
  }
  void TearDown() override {
    g_track_allocs = false;
    EXPECT_LT(g_largest_alloc.load(), size_t(1) << 20) << "the loader allocated for a count the file cannot hold";
  }
  // A file holding one empty frame, with one count field overwritten.
  static std::vector<uint8_t> withCount(size_t field_offset, uint64_t count, size_t extra = 64) {
    std::vector<uint8_t> b = captureBytes({emptyStream()});
    b.resize(b.size() + extra, 0);
    std::memcpy(b.data() + field_offset, &count, sizeof count);
    return b;
  }
};

TEST_F(HugeCounts, FrameCount) {
  std::vector<uint8_t> b = captureBytes({emptyStream()});
  for (uint32_t n : {2u, 1000u, 0x10000000u, 0xffffffffu}) {
    poke(b, 12, n);
    const std::string why = refusal(b);
    EXPECT_NE(why.find("frame count " + std::to_string(n) + " larger than the file"), std::string::npos) << why;
  }
}

TEST_F(HugeCounts, ArrayCounts) {
  const uint64_t counts[] = {1ull << 20, 1ull << 32, 1ull << 40, 1ull << 62, ~0ull, ~0ull / 4};
  for (uint64_t n : counts) {
    SCOPED_TRACE("count " + std::to_string(n));
    expectRefused(withCount(kFrame0 + kFCounts, n), "batch count " + std::to_string(n) + " larger than the file");
    expectRefused(withCount(kFrame0 + kFCounts + 8, n), "transform count larger than the file");
    expectRefused(withCount(kFrame0 + kFCounts + 16, n), "state count larger than the file");
    expectRefused(withCount(kFrame0 + kFCounts + 24, n), "vertex data larger than the file");
    expectRefused(withCount(kFrame0 + kFCounts + 32, n), "index count larger than the file");
  }
}

TEST_F(HugeCounts, BatchVertexAndIndexCounts) {
  // Counts inside a batch are checked against the arrays, not allocated.
  std::vector<uint8_t> b = captureBytes(sampleFrames());
  poke(b, batchField(0, kBVertexCount), 0xffffffffu);
  expectRefused(b, "vertex data out of range");
  b = captureBytes(sampleFrames());
  poke(b, batchField(0, kBIndexCount), 0xfffffffcu);
  expectRefused(b, "indices out of range");
}

TEST(RsfRefuse, TrailingGarbage) {
  const std::vector<uint8_t> good = captureBytes(sampleFrames());
  for (size_t extra : {1, 3, 60, 1000}) {
    std::vector<uint8_t> b = good;
    b.insert(b.end(), extra, 0xab);
    expectRefused(b, std::to_string(extra) + " unexpected bytes after the last frame");
  }
  // A frame count lower than the frames present leaves the rest as trailing bytes.
  std::vector<uint8_t> b = good;
  poke(b, 12, 1u);
  expectRefused(b, std::to_string(frameBytes(emptyStream())) + " unexpected bytes");
}

TEST(RsfRefuse, FlippedIndexByte) {
  const std::vector<uint8_t> good = captureBytes(sampleFrames());
  const size_t idx = frame0Indices();
  ASSERT_EQ(peek<uint32_t>(good, idx + 4 * 7), 1u);  // lines batch, second index
  // Index 7 belongs to the lines batch (3 vertices); 1 -> 0x01000001.
  std::vector<uint8_t> b = good;
  b[idx + 4 * 7 + 3] ^= 0x01;
  expectRefused(b, "batch 1: index 16777217 past the batch's vertices");
  // 1 -> 3: just past the end.
  b = good;
  b[idx + 4 * 7] ^= 0x02;
  expectRefused(b, "batch 1: index 3 past the batch's vertices");
  // A triangle index.
  b = good;
  b[idx + 4 * 5] ^= 0x80;  // 3 -> 131
  expectRefused(b, "batch 0: index 131 past the batch's vertices");
}

TEST(RsfRefuse, FlippedBatchFields) {
  const std::vector<uint8_t> good = captureBytes(sampleFrames());
  auto flipped = [&](size_t at, uint8_t mask) {
    std::vector<uint8_t> b = good;
    b[at] ^= mask;
    return b;
  };
  expectRefused(flipped(batchField(2, kBIndexOffset), 0x04), "batch 2: indices out of range");          // 10 -> 14
  expectRefused(flipped(batchField(1, kBIndexOffset + 7), 0x80), "batch 1: indices out of range");      // huge
  expectRefused(flipped(batchField(2, kBIndexCount), 0x01), "batch 2: indices out of range");           // 2 -> 3
  expectRefused(flipped(batchField(0, kBIndexCount), 0x01), "batch 0: index count is not a multiple");  // 6 -> 7
  expectRefused(flipped(batchField(1, kBIndexCount), 0x01), "batch 1: index count is not a multiple");  // 4 -> 5
  expectRefused(flipped(batchField(1, kBTransform), 0x02), "batch 1: transform index out of range");
  expectRefused(flipped(batchField(0, kBState + 3), 0x10), "batch 0: state index out of range");
  expectRefused(flipped(batchField(2, kBDataOffset), 0x01), "batch 2: vertex data out of range");        // 56 -> 57
  expectRefused(flipped(batchField(2, kBDataOffset + 7), 0x01), "batch 2: vertex data out of range");
  expectRefused(flipped(batchField(2, kBAttribs), 0x01), "batch 2: vertex data out of range");           // + normal
  expectRefused(flipped(batchField(1, kBAttribs + 1), 0x10), "batch 1: unknown attribute bits");
  expectRefused(flipped(batchField(0, kBVertexCount), 0x08), "batch 0: vertex data out of range");       // 4 -> 12
  expectRefused(flipped(batchField(0, kBVertexCount), 0x04), "batch 0: index 0 past the batch's vertices");  // 4 -> 0
  expectRefused(flipped(batchField(0, kBPrim), 0x04), "unknown primitive kind 6");
  expectRefused(flipped(batchField(1, kBKind), 0x04), "unknown source kind 6");
  expectRefused(flipped(batchField(1, kBEyeSpace), 0x08), "unknown eye space 10");
  expectRefused(flipped(kFrame0, 0x01), "missing frame tag");
  expectRefused(flipped(kFrame0 + kFEnd, 0x08), "unknown frame end reason 9");
  // The reason names the frame and where it starts.
  const size_t frame1 = kFileHeader + frameBytes(sampleStream());
  const std::string why = refusal(flipped(frame1 + kFEnd, 0x40));  // Exit (5) -> 69
  EXPECT_EQ(why, "frame 1 (byte " + std::to_string(frame1) + "): unknown frame end reason 69");
}

TEST(RsfRefuse, EveryFlippedByteIsSafe) {
  // Flipping any bit of the header or the batch table either leaves a file
  // that still validates or is refused; it never reads out of bounds.
  const std::vector<uint8_t> good = captureBytes(sampleFrames());
  const size_t end = kFrame0Batches + 3 * kBatchBytes;
  for (size_t at = 0; at < end; ++at) {
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<uint8_t> b = good;
      b[at] ^= uint8_t(1u << bit);
      std::vector<Stream> frames;
      std::string error;
      if (parseCapture(b.data(), b.size(), frames, error)) {
        ASSERT_EQ(frames.size(), 2u);
        EXPECT_EQ(validate(frames[0]), "") << at << ":" << bit;
      } else {
        EXPECT_FALSE(error.empty()) << at << ":" << bit;
        EXPECT_TRUE(frames.empty());
      }
    }
  }
}

// ---------------------------------------------------------------------------
// The clear colour (version 2)

TEST(RsfClearColor, RoundTripsBitExactly) {
  Stream a = emptyStream(), b = emptyStream(), c = sampleStream();
  a.cleared = true;  // cleared to GL's default colour
  b.cleared = true;
  b.clear_color = {1.0f, 0.0f, 1.17549435e-38f, 0.999999940f};  // 1, 0, the smallest normal float, the float below 1
  c.clear_color = {0.1f, 0.2f, 0.3f, 0.4f};
  const std::vector<Stream> frames = {a, b, c, emptyStream()};
  for (const Stream& s : frames) ASSERT_EQ(validate(s), "");
  const std::vector<uint8_t> bytes = captureBytes(frames);
  std::vector<Stream> got;
  std::string error;
  ASSERT_TRUE(parseCapture(bytes.data(), bytes.size(), got, error)) << error;
  ASSERT_EQ(got.size(), frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    expectSameStream(frames[i], got[i]);
  }
  EXPECT_TRUE(got[0].cleared);
  EXPECT_EQ(got[0].clear_color, (std::array<float, 4>{0, 0, 0, 0}));
  EXPECT_FALSE(got[3].cleared);
  EXPECT_EQ(captureBytes(got), bytes);
}

TEST(RsfClearColor, ClearResetsIt) {
  Stream s = sampleStream();
  s.clear();
  EXPECT_FALSE(s.cleared);
  EXPECT_EQ(s.clear_color, (std::array<float, 4>{0, 0, 0, 0}));
}

TEST(RsfClearColor, ValidateHoldsItToZeroOneAndZeroUnlessCleared) {
  Stream s = emptyStream();
  s.cleared = true;
  for (float bad : {-0.25f, 1.0001f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()})
    for (int i = 0; i < 4; ++i) {
      Stream t = s;
      t.clear_color[i] = bad;
      EXPECT_NE(validate(t).find("clear colour component"), std::string::npos) << bad << " at " << i;
    }
  s.clear_color = {-0.0f, 0, 0, 0};  // -0 is in range
  EXPECT_EQ(validate(s), "");
  s.cleared = false;
  s.clear_color = {0, 0, 0.5f, 0};
  EXPECT_EQ(validate(s), "clear colour set but the frame was not cleared");
}

TEST(RsfRefuse, BadClearColorOrFlag) {
  const std::vector<uint8_t> good = captureBytes(sampleFrames());
  const size_t frame1 = kFileHeader + frameBytes(sampleStream());
  std::vector<uint8_t> b = good;
  poke(b, kFrame0 + kFClearColor + 4, 1.5f);
  expectRefused(b, "frame 0 (byte 16): clear colour component 1.5");
  b = good;
  poke(b, kFrame0 + kFClearColor + 12, std::numeric_limits<float>::quiet_NaN());
  expectRefused(b, "clear colour component nan outside [0, 1]");
  b = good;
  poke(b, kFrame0 + kFClearColor, -1.0f);
  expectRefused(b, "outside [0, 1]");
  for (uint32_t flag : {2u, 0x100u, 0xffffffffu}) {
    b = good;
    poke(b, frame1 + kFCleared, flag);
    expectRefused(b, "frame 1 (byte " + std::to_string(frame1) + "): bad cleared flag " + std::to_string(flag));
  }
  b = good;
  poke(b, kFrame0 + kFCleared, 0u);  // a colour on a frame not cleared
  expectRefused(b, "clear colour set but the frame was not cleared");
  b = good;
  poke(b, frame1 + kFCleared, 1u);  // the empty frame cleared to (0, 0, 0, 0): fine
  std::vector<Stream> got;
  std::string error;
  ASSERT_TRUE(parseCapture(b.data(), b.size(), got, error)) << error;
  EXPECT_TRUE(got[1].cleared);
}

// ---------------------------------------------------------------------------
// Version 2 files: no draws not captured in the frame header.

TEST(RsfVersion2, LoadsWithNoDrawsNotCaptured) {
  const std::vector<Stream> frames = sampleFrames();
  const std::vector<uint8_t> v2 = asVersion2(captureBytes(frames, 3), frames);
  ASSERT_EQ(v2.size(), kFileHeader + frameBytes(frames[0], 2) + frameBytes(frames[1], 2));
  EXPECT_EQ(peek<uint64_t>(v2, kFrame0 + kFCountsV2), 3u);  // batches right after the cleared flag
  std::vector<Stream> got;
  std::string error;
  ASSERT_TRUE(parseCapture(v2.data(), v2.size(), got, error)) << error;
  ASSERT_EQ(got.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    Stream want = frames[i];
    want.not_captured = {};
    for (Batch& b : want.batches) b.eye_space = EyeSpace::FixedFunction;
    expectSameStream(want, got[i]);
  }
  // The writer's version 2 mode gives the same bytes (dropping the counts).
  EXPECT_EQ(captureBytes(frames, 2), v2);
  for (size_t n = 0; n < v2.size(); ++n) {
    SCOPED_TRACE("prefix of " + std::to_string(n) + " bytes");
    refusal(std::vector<uint8_t>(v2.begin(), v2.begin() + n));
    if (::testing::Test::HasFailure()) break;
  }
}

// ---------------------------------------------------------------------------
// Version 1 files: no clear colour in the frame header.

TEST(RsfVersion1, LoadsWithNoClearColor) {
  const std::vector<Stream> frames = sampleFrames();
  const std::vector<uint8_t> v1 = asVersion1(captureBytes(frames, 3), frames);
  ASSERT_EQ(v1.size(), kFileHeader + frameBytes(frames[0], 1) + frameBytes(frames[1], 1));
  EXPECT_EQ(peek<uint32_t>(v1, 8), 1u);
  EXPECT_EQ(peek<uint64_t>(v1, kFrame0 + kFCountsV1), 3u);  // batches right after the end reason
  std::vector<Stream> got;
  std::string error;
  ASSERT_TRUE(parseCapture(v1.data(), v1.size(), got, error)) << error;
  ASSERT_EQ(got.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    Stream want = frames[i];
    want.clear_color = {0, 0, 0, 0};
    want.cleared = false;
    want.not_captured = {};
    for (Batch& b : want.batches) b.eye_space = EyeSpace::FixedFunction;
    expectSameStream(want, got[i]);
    EXPECT_EQ(validate(got[i]), "");
  }
  // The writer's version 1 mode gives the same bytes (dropping the colour).
  EXPECT_EQ(captureBytes(frames, 1), v1);
  EXPECT_EQ(captureBytes(got, 1), v1);
}

TEST_F(RsfFile, Version1FileLoadsFromDisk) {
  const std::vector<Stream> frames = sampleFrames();
  writeAll(path("old.rsf"), asVersion1(captureBytes(frames, 3), frames));
  std::vector<Stream> loaded;
  std::string error;
  ASSERT_TRUE(loadCapture(path("old.rsf"), loaded, error)) << error;
  ASSERT_EQ(loaded.size(), 2u);
  EXPECT_FALSE(loaded[0].cleared);
  EXPECT_EQ(loaded[0].clear_color, (std::array<float, 4>{0, 0, 0, 0}));
  EXPECT_EQ(loaded[0].batches.size(), 3u);
  EXPECT_EQ(loaded[1].frame, frames[1].frame);
  // Saved again, it is a version 4 file with the same frames.
  ASSERT_TRUE(saveCapture(path("new.rsf"), loaded, error)) << error;
  EXPECT_EQ(peek<uint32_t>(readAll(path("new.rsf")), 8), kRsfVersion);
  std::vector<Stream> again;
  ASSERT_TRUE(loadCapture(path("new.rsf"), again, error)) << error;
  for (size_t i = 0; i < 2; ++i) expectSameStream(loaded[i], again[i]);
}

TEST(RsfVersion1, EveryTruncationRefused) {
  const std::vector<Stream> frames = sampleFrames();
  const std::vector<uint8_t> v1 = asVersion1(captureBytes(frames, 3), frames);
  for (size_t n = 0; n < v1.size(); ++n) {
    SCOPED_TRACE("prefix of " + std::to_string(n) + " bytes");
    refusal(std::vector<uint8_t>(v1.begin(), v1.begin() + n));
    if (::testing::Test::HasFailure()) break;
  }
}

TEST(RsfVersion1, CountsCheckedAtTheirVersion1Offsets) {
  const Stream e = emptyStream();
  const std::vector<uint8_t> v1 = asVersion1(captureBytes({e}, 3), {e});
  ASSERT_EQ(v1.size(), kFileHeader + kFrameHeaderV1);
  auto withCount = [&](size_t field, uint64_t count) {
    std::vector<uint8_t> b = v1;
    b.resize(b.size() + 64, 0);
    std::memcpy(b.data() + kFrame0 + kFCountsV1 + field, &count, 8);
    return b;
  };
  const uint64_t n = 1ull << 40;
  expectRefused(withCount(0, n), "frame 0 (byte 16): batch count " + std::to_string(n) + " larger than the file");
  expectRefused(withCount(8, n), "transform count larger than the file");
  expectRefused(withCount(16, n), "state count larger than the file");
  expectRefused(withCount(24, n), "vertex data larger than the file");
  expectRefused(withCount(32, n), "index count larger than the file");
  std::vector<uint8_t> b = v1;
  poke(b, kFrame0 + kFEnd, 6u);
  expectRefused(b, "unknown frame end reason 6");
}

TEST(RsfVersion1, FrameCountCheckedAgainstVersion1Headers) {
  // Four empty frames take 4 x 60 bytes in version 1: loadable there, while
  // the same bytes labelled version 2 cannot hold four 80-byte headers.
  const std::vector<Stream> frames(4, emptyStream());
  const std::vector<uint8_t> v1 = asVersion1(captureBytes(frames, 3), frames);
  ASSERT_EQ(v1.size(), kFileHeader + 4 * kFrameHeaderV1);
  std::vector<Stream> got;
  std::string error;
  ASSERT_TRUE(parseCapture(v1.data(), v1.size(), got, error)) << error;
  EXPECT_EQ(got.size(), 4u);
  std::vector<uint8_t> b = v1;
  poke(b, 8, 2u);
  expectRefused(b, "frame count 4 larger than the file");
  b = v1;
  poke(b, 12, 5u);
  expectRefused(b, "frame count 5 larger than the file");
}

// ---------------------------------------------------------------------------
// The writer

TEST_F(RsfFile, FinishRenamesAtomically) {
  const std::string p = path("c.rsf");
  const std::string tmp = p + ".tmp." + std::to_string(::getpid());
  std::string error;
  CaptureWriter w;
  ASSERT_TRUE(w.open(p, error)) << error;
  EXPECT_FALSE(fs::exists(p));
  EXPECT_TRUE(fs::exists(tmp));
  ASSERT_TRUE(w.append(sampleStream(), error)) << error;
  EXPECT_FALSE(fs::exists(p));
  ASSERT_TRUE(w.append(emptyStream(), error)) << error;
  EXPECT_FALSE(fs::exists(p));
  EXPECT_EQ(entries(), std::vector<std::string>{"c.rsf.tmp." + std::to_string(::getpid())});
  ASSERT_TRUE(w.finish(error)) << error;
  EXPECT_TRUE(fs::exists(p));
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_EQ(entries(), std::vector<std::string>{"c.rsf"});
  EXPECT_EQ(readAll(p), captureBytes(sampleFrames()));
  // finish() twice is an error, and leaves the file alone.
  EXPECT_FALSE(w.finish(error));
  EXPECT_FALSE(error.empty());
  EXPECT_EQ(entries(), std::vector<std::string>{"c.rsf"});
}

TEST_F(RsfFile, FinishReplacesExistingFile) {
  const std::string p = path("d.rsf");
  writeAll(p, {'o', 'l', 'd'});
  std::string error;
  CaptureWriter w;
  ASSERT_TRUE(w.open(p, error)) << error;
  ASSERT_TRUE(w.append(sampleStream(), error)) << error;
  EXPECT_EQ(readAll(p), (std::vector<uint8_t>{'o', 'l', 'd'}));  // untouched until finish()
  ASSERT_TRUE(w.finish(error)) << error;
  EXPECT_EQ(readAll(p), captureBytes({sampleStream()}));
  EXPECT_EQ(entries(), std::vector<std::string>{"d.rsf"});
}

TEST_F(RsfFile, AbandonLeavesNothing) {
  std::string error;
  CaptureWriter w;
  ASSERT_TRUE(w.open(path("e.rsf"), error)) << error;
  ASSERT_TRUE(w.append(sampleStream(), error)) << error;
  EXPECT_EQ(entries().size(), 1u);
  w.abandon();
  EXPECT_FALSE(w.isOpen());
  EXPECT_TRUE(entries().empty());
  w.abandon();  // harmless when closed
  EXPECT_FALSE(w.append(sampleStream(), error));
  EXPECT_EQ(error, "capture not open");
  EXPECT_FALSE(w.finish(error));
  EXPECT_TRUE(entries().empty());
}

TEST_F(RsfFile, DestructorAbandons) {
  std::string error;
  {
    CaptureWriter w;
    ASSERT_TRUE(w.open(path("f.rsf"), error)) << error;
    ASSERT_TRUE(w.append(sampleStream(), error)) << error;
  }
  EXPECT_TRUE(entries().empty());
}

TEST_F(RsfFile, ReopenAbandonsThePrevious) {
  std::string error;
  CaptureWriter w;
  ASSERT_TRUE(w.open(path("g.rsf"), error)) << error;
  ASSERT_TRUE(w.append(sampleStream(), error)) << error;
  ASSERT_TRUE(w.open(path("h.rsf"), error)) << error;
  EXPECT_EQ(w.frames(), 0u);
  ASSERT_TRUE(w.append(emptyStream(), error)) << error;
  ASSERT_TRUE(w.finish(error)) << error;
  EXPECT_EQ(entries(), std::vector<std::string>{"h.rsf"});
  EXPECT_EQ(readAll(path("h.rsf")), captureBytes({emptyStream()}));
}

TEST_F(RsfFile, OpenFailsInMissingDirectory) {
  std::string error;
  CaptureWriter w;
  EXPECT_FALSE(w.open(path("no/such/dir/x.rsf"), error));
  EXPECT_FALSE(error.empty());
  EXPECT_FALSE(w.isOpen());
  EXPECT_TRUE(entries().empty());
  EXPECT_FALSE(saveCapture(path("no/x.rsf"), sampleFrames(), error));
  EXPECT_TRUE(entries().empty());
}

TEST_F(RsfFile, FailedRenameLeavesNoTemporary) {
  // PATH is a non-empty directory: the rename fails, and the temporary goes.
  const std::string p = path("busy.rsf");
  fs::create_directory(p);
  writeAll(p + "/keep", {1});
  std::string error;
  CaptureWriter w;
  ASSERT_TRUE(w.open(p, error)) << error;
  ASSERT_TRUE(w.append(sampleStream(), error)) << error;
  EXPECT_FALSE(w.finish(error));
  EXPECT_NE(error.find(p), std::string::npos) << error;
  EXPECT_FALSE(w.isOpen());
  EXPECT_EQ(entries(), std::vector<std::string>{"busy.rsf"});
}

// ---------------------------------------------------------------------------
// Version 4: the texture environment and alpha test in the states, and the
// frame's textures, each version's texels once per file.

ProgramTexture checker(uint32_t name, uint64_t version, uint32_t w, uint32_t h) {
  ProgramTexture t;
  t.name = name;
  t.version = version;
  t.width = w;
  t.height = h;
  t.base_format = 0x1907;  // GL_RGB
  t.min_filter = 0x2600;   // GL_NEAREST
  t.wrap_s = 0x812F;       // GL_CLAMP_TO_EDGE
  auto rgba = std::make_shared<std::vector<uint8_t>>(size_t(w) * h * 4);
  for (size_t i = 0; i < rgba->size(); ++i) (*rgba)[i] = uint8_t(i * 7 + version);
  t.rgba = rgba;
  return t;
}

TEST(RsfVersion4, TexturesAndFragmentStateRoundTrip) {
  Stream a = sampleStream(), b = sampleStream();
  a.states[0].texture_env_mode[0] = 0x1E01;  // GL_REPLACE
  a.states[0].alpha_func = 0x0204;           // GL_GREATER
  a.states[0].alpha_ref = 0.5f;
  a.states[0].texture_env_color = {0.25f, 0.5f, 0.75f, 1.0f};
  a.textures = {checker(3, 10, 4, 2), checker(5, 11, 1, 1)};
  b.textures = {checker(3, 10, 4, 2), checker(5, 12, 2, 2)};  // texture 3 unchanged, 5 re-specified
  ASSERT_EQ(validate(a), "");
  ASSERT_EQ(validate(b), "");
  std::vector<uint8_t> out;
  std::unordered_set<uint64_t> written;
  serializeStream(a, out, kRsfVersion, nullptr, &written);
  const size_t first = out.size();
  serializeStream(b, out, kRsfVersion, nullptr, &written);
  // The second frame holds the texels of version 12 only.
  EXPECT_EQ(out.size() - first, frameBytes(b) + 2 * (4 + 8 + 7 * 4 + 1) + 2 * 2 * 4);
  std::vector<uint8_t> file(kFileHeader);
  std::memcpy(file.data(), "RESTYLE\x1a", 8);
  const uint32_t version = kRsfVersion, n = 2;
  std::memcpy(file.data() + 8, &version, 4);
  std::memcpy(file.data() + 12, &n, 4);
  file.insert(file.end(), out.begin(), out.end());
  std::vector<Stream> got;
  std::string error;
  ASSERT_TRUE(parseCapture(file.data(), file.size(), got, error)) << error;
  ASSERT_EQ(got.size(), 2u);
  expectSameStream(a, got[0]);
  expectSameStream(b, got[1]);
  EXPECT_EQ(got[1].textures[0].rgba, got[0].textures[0].rgba);  // shared, not copied
  // The second frame alone refers to texels no frame before it holds.
  std::vector<uint8_t> alone(file.begin(), file.begin() + kFileHeader);
  const uint32_t one = 1;
  std::memcpy(alone.data() + 12, &one, 4);
  alone.insert(alone.end(), out.begin() + long(first), out.end());
  EXPECT_FALSE(parseCapture(alone.data(), alone.size(), got, error));
  EXPECT_NE(error.find("refers to texels no earlier frame holds"), std::string::npos) << error;
}

TEST(RsfVersion4, Version3StatesLoadWithDefaultFragmentState) {
  const std::vector<Stream> frames = sampleFrames();
  const std::vector<uint8_t> v3 = captureBytes(frames, 3);
  ASSERT_EQ(v3.size(), kFileHeader + frameBytes(frames[0], 3) + frameBytes(frames[1], 3));
  std::vector<Stream> got;
  std::string error;
  ASSERT_TRUE(parseCapture(v3.data(), v3.size(), got, error)) << error;
  ASSERT_EQ(got.size(), 2u);
  const RenderState defaults;
  for (const RenderState& st : got[0].states) {
    EXPECT_EQ(st.texture_env_mode, defaults.texture_env_mode);
    EXPECT_EQ(st.alpha_func, defaults.alpha_func);
  }
  expectSameStream(frames[0], got[0]);
}

TEST(RsfVersion4, BadTexturesRefused) {
  Stream s = sampleStream();
  s.textures = {checker(3, 10, 4, 2)};
  std::vector<uint8_t> bytes = captureBytes({s});
  std::vector<Stream> got;
  std::string error;
  ASSERT_TRUE(parseCapture(bytes.data(), bytes.size(), got, error)) << error;
  // Every truncation is refused.
  for (size_t n = bytes.size() - 4 * 2 * 4 - 41 - 8; n < bytes.size(); ++n) {
    std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + long(n));
    EXPECT_FALSE(parseCapture(cut.data(), cut.size(), got, error)) << n;
  }
  // A texture of size 0, and one listed twice.
  Stream zero = s;
  zero.textures[0].width = 0;
  zero.textures[0].rgba = std::make_shared<std::vector<uint8_t>>();
  EXPECT_EQ(validate(zero), "texture 0: bad size");
  Stream twice = s;
  twice.textures.push_back(checker(3, 13, 1, 1));
  EXPECT_EQ(validate(twice), "texture 1: texture 3 listed twice");
}

}  // namespace
}  // namespace restyle::scene
