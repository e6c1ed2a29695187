// The state mirror on hand-fed command sequences, with the expected Stream
// arrays written out. Calls go to the mirror the way the hooks send them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "intercept/assemble.h"
#include "intercept/convert.h"
#include "intercept/mirror.h"
#include "tests/unit/fake_sink.h"

namespace ri = restyle::intercept;
namespace rs = restyle::scene;
using ri::Op;

namespace {

uint32_t u(float f) {
  uint32_t r;
  std::memcpy(&r, &f, 4);
  return r;
}

// GL enums the tests use.
enum : uint32_t {
  kTriangles = 4, kQuads = 7, kLines = 1, kPolygon = 9, kTriangleStrip = 5,
  kModelview = 0x1700, kProjection = 0x1701, kCompile = 0x1300, kCompileAndExecute = 0x1301,
  kVertexArray = 0x8074, kColorArray = 0x8076, kNormalArray = 0x8075, kArrayBuffer = 0x8892,
  kElementArrayBuffer = 0x8893, kLighting = 0x0B50, kLight0 = 0x4000, kPosition = 0x1203, kDiffuse = 0x1201,
  kFront = 0x0404, kEnableBit = 0x2000, kLightingBit = 0x40,
};

class MirrorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ri::fakeFrames().clear();
    ri::fakeConfig().max_frame_vertices = 32'000'000;
    ri::g_fake_recording = true;
    ctx = std::make_unique<ri::Context>(1, std::make_shared<ri::ShareGroup>(), ri::Context::Api::OSMesa);
    ctx->initDrawable(0, 0, 64, 48, true);
  }
  void color(float r, float g, float b, float a = 1) { ctx->call(Op::Color, {u(r), u(g), u(b), u(a)}); }
  void normal(float x, float y, float z) { ctx->call(Op::Normal, {u(x), u(y), u(z)}); }
  void v(float x, float y, float z = 0) { ctx->vertex(x, y, z, 1); }
  void triangle(float ox = 0) {
    ctx->call(Op::Begin, {kTriangles});
    v(ox + 0, 0);
    v(ox + 1, 0);
    v(ox + 0, 1);
    ctx->call(Op::End, {});
  }
  const rs::Stream& frame() {
    ctx->endFrame(rs::FrameEnd::Finish, true);
    EXPECT_FALSE(ri::fakeFrames().empty());
    const rs::Stream& s = ri::fakeFrames().back();
    EXPECT_EQ(rs::validate(s), "");
    return s;
  }
  std::vector<uint32_t> indicesOf(const rs::Stream& s, size_t b) {
    const rs::Batch& bt = s.batches[b];
    return {s.batchIndices(bt), s.batchIndices(bt) + bt.index_count};
  }
  std::vector<float> positionsOf(const rs::Stream& s, size_t b) {
    const rs::Batch& bt = s.batches[b];
    const uint32_t stride = rs::layoutOf(bt.attribs).stride;
    std::vector<float> out;
    for (uint32_t i = 0; i < bt.vertex_count; ++i)
      for (int k = 0; k < 3; ++k) out.push_back(s.vertices(bt)[size_t(i) * stride + k]);
    return out;
  }
  std::unique_ptr<ri::Context> ctx;
};

}  // namespace

// --- decomposition -------------------------------------------------------

TEST(Decompose, EveryModeWithGlWinding) {
  auto run = [](uint32_t mode, uint32_t n) {
    std::vector<uint32_t> out;
    ri::decompose(mode, n, out);
    return out;
  };
  using V = std::vector<uint32_t>;
  EXPECT_EQ(run(ri::kGlPoints, 3), (V{0, 1, 2}));
  EXPECT_EQ(run(ri::kGlLines, 5), (V{0, 1, 2, 3}));  // the fifth vertex is incomplete
  EXPECT_EQ(run(ri::kGlLineStrip, 4), (V{0, 1, 1, 2, 2, 3}));
  EXPECT_EQ(run(ri::kGlLineLoop, 3), (V{0, 1, 1, 2, 2, 0}));
  EXPECT_EQ(run(ri::kGlLineLoop, 1), V{});
  EXPECT_EQ(run(ri::kGlTriangles, 7), (V{0, 1, 2, 3, 4, 5}));
  //  1---3---5      odd triangles swap their first two vertices so all
  //  | \ | \ |      keep the strip's winding: (0 1 2) (2 1 3) (2 3 4) (4 3 5)
  //  0---2---4
  EXPECT_EQ(run(ri::kGlTriangleStrip, 6), (V{0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5}));
  EXPECT_EQ(run(ri::kGlTriangleFan, 5), (V{0, 1, 2, 0, 2, 3, 0, 3, 4}));
  EXPECT_EQ(run(ri::kGlPolygon, 4), (V{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(run(ri::kGlQuads, 9), (V{0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7}));
  //  1---3---5      quad i is 2i, 2i+1, 2i+3, 2i+2
  //  |   |   |
  //  0---2---4
  EXPECT_EQ(run(ri::kGlQuadStrip, 6), (V{0, 1, 3, 0, 3, 2, 2, 3, 5, 2, 5, 4}));
  EXPECT_EQ(run(ri::kGlQuadStrip, 3), V{});
  EXPECT_EQ(run(ri::kGlTriangles, 0), V{});
}

TEST(Decompose, CountsMatchGlForAllSizes) {
  for (uint32_t n = 0; n < 40; ++n) {
    std::vector<uint32_t> out;
    EXPECT_EQ(ri::decompose(ri::kGlTriangleStrip, n, out), n >= 3 ? 3 * (n - 2) : 0);
    out.clear();
    EXPECT_EQ(ri::decompose(ri::kGlQuads, n, out), 6 * (n / 4));
    out.clear();
    EXPECT_EQ(ri::decompose(ri::kGlQuadStrip, n, out), n >= 4 ? 6 * ((n - 2) / 2) : 0);
    out.clear();
    EXPECT_EQ(ri::decompose(ri::kGlLineLoop, n, out), n >= 2 ? 2 * n : 0);
    for (uint32_t i : out) EXPECT_LT(i, n);
  }
}

// --- type conversion -----------------------------------------------------

TEST(Convert, NormalizedTypesAsGl21) {
  EXPECT_FLOAT_EQ(ri::normalized(uint8_t(255)), 1.0f);
  EXPECT_FLOAT_EQ(ri::normalized(uint8_t(0)), 0.0f);
  EXPECT_FLOAT_EQ(ri::normalized(uint8_t(128)), 128.0f / 255.0f);
  EXPECT_FLOAT_EQ(ri::normalized(int8_t(127)), 1.0f);
  EXPECT_FLOAT_EQ(ri::normalized(int8_t(-128)), -1.0f);
  EXPECT_FLOAT_EQ(ri::normalized(int8_t(100)), 201.0f / 255.0f);
  EXPECT_FLOAT_EQ(ri::normalized(uint16_t(65535)), 1.0f);
  EXPECT_FLOAT_EQ(ri::normalized(int16_t(-32768)), -1.0f);
  EXPECT_FLOAT_EQ(ri::normalized(uint32_t(0xffffffffu)), 1.0f);
  EXPECT_FLOAT_EQ(ri::normalized(int32_t(INT32_MIN)), -1.0f);
  EXPECT_FLOAT_EQ(ri::halfToFloat(0x3C00), 1.0f);
  EXPECT_FLOAT_EQ(ri::halfToFloat(0xC000), -2.0f);
  EXPECT_FLOAT_EQ(ri::halfToFloat(0x0001), std::ldexp(1.0f, -24));
}

TEST(Convert, ReadComponentUnaligned) {
  uint8_t buf[32] = {};
  const double d = -2.5;
  std::memcpy(buf + 3, &d, 8);
  EXPECT_FLOAT_EQ(ri::readComponent(buf + 3, ri::kGlDouble, 0, false), -2.5f);
  const int16_t s[2] = {7, -32768};
  std::memcpy(buf + 1, s, 4);
  EXPECT_FLOAT_EQ(ri::readComponent(buf + 1, ri::kGlShort, 1, false), -32768.0f);
  EXPECT_FLOAT_EQ(ri::readComponent(buf + 1, ri::kGlShort, 1, true), -1.0f);
}

// --- immediate mode --------------------------------------------------------

TEST_F(MirrorTest, ColouredQuadIsTwoTrianglesWithInterleavedAttributes) {
  ctx->call(Op::Begin, {kQuads});
  color(1, 0, 0);
  v(0, 0);
  color(0, 1, 0);
  v(1, 0);
  v(1, 1);
  color(0, 0, 1, 0.5f);
  v(0, 1);
  ctx->call(Op::End, {});
  const rs::Stream& s = frame();
  ASSERT_EQ(s.batches.size(), 1u);
  const rs::Batch& b = s.batches[0];
  EXPECT_EQ(b.primitive, rs::Primitive::Triangles);
  EXPECT_EQ(b.attribs, rs::kAttribColor);
  EXPECT_EQ(b.source.kind, rs::SourceKind::Immediate);
  EXPECT_EQ(indicesOf(s, 0), (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  const std::vector<float> expected = {0, 0, 0, 1, 1, 0, 0, 1,  1, 0, 0, 1, 0, 1, 0, 1,
                                       1, 1, 0, 1, 0, 1, 0, 1,  0, 1, 0, 1, 0, 0, 1, 0.5f};
  EXPECT_EQ(std::vector<float>(s.vertices(b), s.vertices(b) + 32), expected);
  EXPECT_EQ(s.transforms[0].viewport, (std::array<int32_t, 4>{0, 0, 64, 48}));
}

TEST_F(MirrorTest, AttributeFirstGivenInsideBeginGetsDefaultsBefore) {
  ctx->call(Op::Begin, {kTriangles});
  v(0, 0);
  normal(1, 0, 0);
  v(1, 0);
  v(0, 1);
  ctx->call(Op::End, {});
  const rs::Stream& s = frame();
  ASSERT_EQ(s.batches.size(), 1u);
  const rs::Batch& b = s.batches[0];
  ASSERT_EQ(b.attribs, rs::kAttribNormal);
  const float* d = s.vertices(b);
  EXPECT_EQ(std::vector<float>(d + 4, d + 7), (std::vector<float>{0, 0, 1}));    // GL's default normal
  EXPECT_EQ(std::vector<float>(d + 11, d + 14), (std::vector<float>{1, 0, 0}));  // given
}

TEST_F(MirrorTest, ConsecutiveBlocksMergeUntilStateChanges) {
  triangle(0);
  triangle(2);
  ctx->call(Op::Enable, {kLighting});
  triangle(4);
  const rs::Stream& s = frame();
  ASSERT_EQ(s.batches.size(), 2u);
  EXPECT_EQ(s.batches[0].vertex_count, 6u);
  EXPECT_EQ(indicesOf(s, 0), (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(s.batches[1].vertex_count, 3u);
  EXPECT_NE(s.batches[0].state, s.batches[1].state);
  EXPECT_TRUE(s.states[s.batches[1].state].enables & rs::kEnableLighting);
}

TEST_F(MirrorTest, InvalidSequencesRecordNothing) {
  ctx->call(Op::End, {});             // glEnd without glBegin
  ctx->call(Op::Begin, {0x1234});     // invalid mode
  v(0, 0);
  v(1, 0);
  v(0, 1);
  ctx->call(Op::End, {});
  ctx->drawArrays(kTriangles, 0, -3);  // negative count
  ctx->call(Op::PopMatrix, {});        // stack underflow
  ctx->call(Op::Begin, {kTriangles});
  ctx->call(Op::Begin, {kTriangles});  // nested glBegin is an error; the first block goes on
  ctx->call(Op::LoadIdentity, {});     // not allowed inside glBegin: ignored
  v(0, 0);
  v(1, 0);
  ctx->call(Op::End, {});              // an incomplete triangle
  ctx->endFrame(rs::FrameEnd::Finish, false);
  EXPECT_TRUE(ri::fakeFrames().empty());
}

// --- matrices --------------------------------------------------------------

TEST_F(MirrorTest, MatricesPerBatchWithPushPop) {
  ctx->call(Op::MatrixMode, {kProjection});
  ctx->multMatrix(ri::ortho(0, 64, 0, 48, -1, 1));
  ctx->call(Op::MatrixMode, {kModelview});
  ctx->call(Op::PushMatrix, {});
  ctx->multMatrix(ri::translation(10, 20, 30));
  triangle();
  ctx->call(Op::PopMatrix, {});
  triangle();
  const rs::Stream& s = frame();
  ASSERT_EQ(s.batches.size(), 2u);
  ASSERT_EQ(s.transforms.size(), 2u);
  const auto& t0 = s.transforms[s.batches[0].transform];
  EXPECT_FLOAT_EQ(t0.modelview[12], 10);
  EXPECT_FLOAT_EQ(t0.modelview[13], 20);
  EXPECT_FLOAT_EQ(t0.modelview[14], 30);
  EXPECT_FLOAT_EQ(t0.projection[0], 2.0f / 64);
  const auto& t1 = s.transforms[s.batches[1].transform];
  EXPECT_FLOAT_EQ(t1.modelview[12], 0);
  EXPECT_EQ(t1.projection, t0.projection);
}

TEST_F(MirrorTest, LightPositionIsStoredInEyeSpace) {
  ctx->multMatrix(ri::translation(0, 0, -5));
  ctx->call(Op::Light, {kLight0, kPosition, u(1), u(2), u(3), u(1)});
  ctx->call(Op::Enable, {kLighting});
  ctx->call(Op::Enable, {kLight0});
  triangle();
  const rs::Stream& s = frame();
  const rs::RenderState& st = s.states[s.batches[0].state];
  EXPECT_EQ(st.lights[0].position, (std::array<float, 4>{1, 2, -2, 1}));
  EXPECT_EQ(st.light_enables, 1u);
  EXPECT_EQ(st.lights[0].diffuse, (std::array<float, 4>{1, 1, 1, 1}));  // GL_LIGHT0's default
}

TEST_F(MirrorTest, PopAttribRestoresOnlyTheSavedGroups) {
  ctx->call(Op::PushAttrib, {kEnableBit});
  ctx->call(Op::Enable, {kLighting});
  ctx->call(Op::Material, {kFront, kDiffuse, u(0.5f), u(0.25f), u(0), u(1)});
  ctx->call(Op::PopAttrib, {});
  triangle();
  const rs::Stream& s = frame();
  const rs::RenderState& st = s.states[s.batches[0].state];
  EXPECT_FALSE(st.enables & rs::kEnableLighting);                                // enable group restored
  EXPECT_EQ(st.material[0].diffuse, (std::array<float, 4>{0.5f, 0.25f, 0, 1}));  // lighting group was not saved
}

// --- display lists -------------------------------------------------------

TEST_F(MirrorTest, ListsReplayWithTheMatricesCurrentAtCall) {
  ctx->newList(5, kCompile);
  ctx->multMatrix(ri::translation(1, 0, 0));
  triangle();
  ctx->endList();
  ctx->endFrame(rs::FrameEnd::Finish, false);
  EXPECT_TRUE(ri::fakeFrames().empty()) << "GL_COMPILE draws nothing";

  ctx->call(Op::PushMatrix, {});
  ctx->call(Op::CallList, {5});
  ctx->call(Op::PopMatrix, {});
  ctx->multMatrix(ri::translation(0, 7, 0));
  ctx->call(Op::CallList, {5});
  const rs::Stream& s = frame();
  ASSERT_EQ(s.batches.size(), 2u);
  for (const auto& b : s.batches) {
    EXPECT_EQ(b.source.kind, rs::SourceKind::DisplayList);
    EXPECT_EQ(b.source.id, 5u);
  }
  EXPECT_FLOAT_EQ(s.transforms[s.batches[0].transform].modelview[12], 1);
  EXPECT_FLOAT_EQ(s.transforms[s.batches[0].transform].modelview[13], 0);
  EXPECT_FLOAT_EQ(s.transforms[s.batches[1].transform].modelview[12], 1);
  EXPECT_FLOAT_EQ(s.transforms[s.batches[1].transform].modelview[13], 7);
}

TEST_F(MirrorTest, CompileAndExecuteDrawsOnceAndRecompileChangesVersion) {
  ctx->newList(1, kCompileAndExecute);
  triangle();
  ctx->endList();
  const rs::Stream& s1 = frame();
  ASSERT_EQ(s1.batches.size(), 1u);
  EXPECT_EQ(s1.batches[0].source.kind, rs::SourceKind::DisplayList);
  const uint32_t v1 = s1.batches[0].source.version;

  ctx->call(Op::CallList, {1});
  const rs::Stream s2 = frame();
  EXPECT_EQ(s2.batches[0].source.version, v1);

  ctx->newList(1, kCompile);
  triangle();
  triangle(3);
  ctx->endList();
  ctx->call(Op::CallList, {1});
  const rs::Stream& s3 = frame();
  ASSERT_EQ(s3.batches.size(), 1u);
  EXPECT_EQ(s3.batches[0].vertex_count, 6u);
  EXPECT_NE(s3.batches[0].source.version, v1);
}

TEST_F(MirrorTest, NestedListsAndCallListsWithBase) {
  ctx->newList(10, kCompile);
  triangle();
  ctx->endList();
  ctx->newList(11, kCompile);
  ctx->multMatrix(ri::translation(0, 0, 1));
  ctx->call(Op::CallList, {10});  // nested
  ctx->endList();
  ctx->call(Op::ListBase, {10});
  const uint8_t names[] = {0, 1, 7};  // 10, 11 and the undefined 17
  ctx->callLists(3, ri::kGlUnsignedByte, names);
  const int16_t more[] = {1};
  ctx->callLists(1, ri::kGlShort, more);
  const rs::Stream& s = frame();
  rs::StreamStats st = rs::statsOf(s);
  EXPECT_EQ(st.primitives[2], 3u);  // list 10 once directly and twice through list 11
  EXPECT_EQ(s.batches.back().source.id, 10u);  // innermost list
}

TEST_F(MirrorTest, DeletedListIsGone) {
  ctx->newList(3, kCompile);
  triangle();
  ctx->endList();
  ctx->deleteLists(1, 5);
  ctx->call(Op::CallList, {3});
  ctx->endFrame(rs::FrameEnd::Finish, false);
  EXPECT_TRUE(ri::fakeFrames().empty());
}

// --- arrays and buffers ---------------------------------------------------

TEST_F(MirrorTest, DrawElementsKeepsOnlyReferencedVerticesOfStridedArrays) {
  // Positions as shorts with a 4-byte gap, colours as normalized ubytes.
  struct Vtx { int16_t x, y; uint8_t pad[4]; };
  const Vtx vs[5] = {{0, 0, {}}, {9, 9, {}}, {1, 0, {}}, {1, 1, {}}, {0, 1, {}}};
  const uint8_t colors[5][4] = {{255, 0, 0, 255}, {0, 0, 0, 0}, {0, 255, 0, 255}, {0, 0, 255, 255}, {255, 255, 255, 255}};
  ctx->setArray(ctx->client().vertex, 2, ri::kGlShort, sizeof(Vtx), vs, false);
  ctx->setArray(ctx->client().color, 4, ri::kGlUnsignedByte, 0, colors, false);
  ctx->enableClientState(kVertexArray, true);
  ctx->enableClientState(kColorArray, true);
  const uint8_t idx[6] = {0, 2, 3, 0, 3, 4};  // element 1 is never used
  ctx->drawElements(kTriangles, 6, ri::kGlUnsignedByte, idx);
  const rs::Stream& s = frame();
  ASSERT_EQ(s.batches.size(), 1u);
  EXPECT_EQ(s.batches[0].source.kind, rs::SourceKind::ClientArray);
  EXPECT_EQ(s.batches[0].vertex_count, 4u);
  EXPECT_EQ(indicesOf(s, 0), (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(positionsOf(s, 0), (std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}));
  const float* c = s.vertices(s.batches[0]) + 4;  // colour of the first vertex
  EXPECT_EQ(std::vector<float>(c, c + 4), (std::vector<float>{1, 0, 0, 1}));
}

TEST_F(MirrorTest, BufferObjectsAreShadowedVersionedAndBoundsChecked) {
  const float pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  ctx->bindBuffer(kArrayBuffer, 7);
  ctx->bufferData(kArrayBuffer, sizeof pos, pos);
  ctx->setArray(ctx->client().vertex, 3, ri::kGlFloat, 0, reinterpret_cast<const void*>(0), false);
  ctx->enableClientState(kVertexArray, true);
  ctx->drawArrays(kTriangles, 0, 3);
  rs::Stream s = frame();
  ASSERT_EQ(s.batches.size(), 1u);
  EXPECT_EQ(s.batches[0].source.kind, rs::SourceKind::BufferObject);
  EXPECT_EQ(s.batches[0].source.id, 7u);
  const uint32_t v1 = s.batches[0].source.version;

  const float moved[] = {5, 5, 5};
  ctx->bufferSubData(kArrayBuffer, 0, sizeof moved, moved);
  ctx->drawArrays(kTriangles, 0, 3);
  s = frame();
  EXPECT_GT(s.batches[0].source.version, v1);
  EXPECT_EQ(positionsOf(s, 0)[0], 5);

  // Four vertices from a three-vertex buffer: GL reads past the end, the mirror refuses.
  ctx->drawArrays(kTriangles, 1, 3);
  ctx->endFrame(rs::FrameEnd::Finish, false);
  EXPECT_EQ(ri::fakeFrames().size(), 2u);

  // A mapped write lands in the shadow at unmap.
  float mapped[9];
  std::memcpy(mapped, pos, sizeof pos);
  ctx->mapBuffer(kArrayBuffer, mapped, 0, UINT64_MAX, 2 /* GL_MAP_WRITE_BIT */);
  mapped[0] = -3;
  ctx->unmapBuffer(kArrayBuffer);
  ctx->drawArrays(kTriangles, 0, 3);
  s = frame();
  EXPECT_EQ(positionsOf(s, 0)[0], -3);
}

TEST_F(MirrorTest, ElementBufferIndices) {
  const float pos[] = {0, 0, 1, 0, 1, 1, 0, 1};
  const uint16_t idx[] = {0, 1, 2, 0, 2, 3};
  ctx->bindBuffer(kArrayBuffer, 1);
  ctx->bufferData(kArrayBuffer, sizeof pos, pos);
  ctx->bindBuffer(kElementArrayBuffer, 2);
  ctx->bufferData(kElementArrayBuffer, sizeof idx, idx);
  ctx->setArray(ctx->client().vertex, 2, ri::kGlFloat, 0, nullptr, false);
  ctx->enableClientState(kVertexArray, true);
  ctx->drawElements(kTriangles, 6, ri::kGlUnsignedShort, reinterpret_cast<const void*>(0));
  ctx->drawElements(kTriangles, 6, ri::kGlUnsignedShort, reinterpret_cast<const void*>(2));  // one index past the end
  const rs::Stream& s = frame();
  ASSERT_EQ(s.batches.size(), 1u);
  EXPECT_EQ(s.batches[0].index_count, 6u);
}

TEST_F(MirrorTest, ListCompiledFromArraysKeepsTheValuesOfCompileTime) {
  float pos[] = {0, 0, 1, 0, 0, 1};
  ctx->setArray(ctx->client().vertex, 2, ri::kGlFloat, 0, pos, false);
  ctx->enableClientState(kVertexArray, true);
  ctx->newList(4, kCompile);
  ctx->drawArrays(kTriangles, 0, 3);
  ctx->endList();
  pos[0] = 100;  // changing the array later does not change the list
  ctx->call(Op::CallList, {4});
  const rs::Stream& s = frame();
  ASSERT_EQ(s.batches.size(), 1u);
  EXPECT_EQ(s.batches[0].source.kind, rs::SourceKind::DisplayList);
  EXPECT_EQ(positionsOf(s, 0)[0], 0);
}

TEST_F(MirrorTest, InterleavedC4ubV3f) {
  struct { uint8_t c[4]; float p[3]; } data[3] = {
      {{255, 0, 0, 255}, {0, 0, 0}}, {{0, 255, 0, 255}, {1, 0, 0}}, {{0, 0, 255, 255}, {0, 1, 0}}};
  ctx->interleavedArrays(0x2A23 /* GL_C4UB_V3F */, 0, data);
  ctx->drawArrays(kTriangles, 0, 3);
  const rs::Stream& s = frame();
  ASSERT_EQ(s.batches.size(), 1u);
  EXPECT_EQ(s.batches[0].attribs, rs::kAttribColor);
  EXPECT_EQ(positionsOf(s, 0), (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}));
  const float* d = s.vertices(s.batches[0]);
  EXPECT_EQ(std::vector<float>(d + 8 + 4, d + 8 + 8), (std::vector<float>{0, 1, 0, 1}));
}

TEST_F(MirrorTest, FramesOverTheCapAreDropped) {
  ri::fakeConfig().max_frame_vertices = 5;
  triangle();
  triangle();  // 6 vertices: over the cap
  ctx->endFrame(rs::FrameEnd::Finish, false);
  EXPECT_TRUE(ri::fakeFrames().empty());
  triangle();  // the next frame is recorded again
  const rs::Stream& s = frame();
  EXPECT_EQ(s.batches.size(), 1u);
}

// --- draws through a shader stage: counted, not recorded -------------------

TEST_F(MirrorTest, DrawsWithAProgramAreCountedNotRecorded) {
  const float vs[] = {0, 0, 1, 0, 0, 1, 1, 1};
  ctx->setArray(ctx->client().vertex, 2, ri::kGlFloat, 0, vs, false);
  ctx->enableClientState(kVertexArray, true);
  triangle();                           // fixed-function: recorded
  ctx->vertexStage().program = 7;       // glUseProgram(7)
  ctx->drawArrays(kTriangles, 0, 3);    // through the program: counted
  const uint32_t idx[] = {0, 1, 2, 1, 3, 2};
  ctx->drawElements(kTriangles, 6, ri::kGlUnsignedInt, idx);
  triangle();                           // immediate mode through the program too
  ctx->unrecordedDraws(2, 40);          // e.g. glMultiDrawElementsBaseVertex
  ctx->vertexStage().program = 0;
  ctx->vertexStage().pipeline = 3;      // a program pipeline
  ctx->drawArrays(kTriangles, 0, 3);
  ctx->vertexStage().pipeline = 0;
  ctx->unrecordedDraws(1, 4);           // an instanced draw with the fixed-function stage
  const rs::Stream& s = frame();
  ASSERT_EQ(s.batches.size(), 1u);
  EXPECT_EQ(s.batches[0].vertex_count, 3u);
  EXPECT_EQ(s.not_captured.draws[uint32_t(rs::NotCaptured::ShaderProgram)], 5u);
  EXPECT_EQ(s.not_captured.draws[uint32_t(rs::NotCaptured::ProgramPipeline)], 1u);
  EXPECT_EQ(s.not_captured.draws[uint32_t(rs::NotCaptured::DrawCommand)], 1u);
  EXPECT_EQ(s.not_captured.vertices, 3u + 6u + 3u + 40u + 3u + 4u);
  EXPECT_EQ(rs::emptyReason(s),
            "5 draws with GLSL programs, 1 draws with program pipelines, 1 instanced, base-vertex or indirect draws "
            "were not captured: 59 vertices against 3 recorded");
  // The next frame starts with no count.
  triangle();
  EXPECT_EQ(frame().not_captured.total(), 0u);
}

TEST_F(MirrorTest, AFrameOfUncapturedDrawsIsHandedOnAndEmpty) {
  ctx->vertexStage().program = 1;
  triangle();
  ctx->endFrame(rs::FrameEnd::ReadPixels, false);  // not "always": handed on all the same
  ASSERT_EQ(ri::fakeFrames().size(), 1u);
  EXPECT_EQ(rs::emptyReason(ri::fakeFrames().back()), "1 draws with GLSL programs were not captured");
  ctx->endFrame(rs::FrameEnd::Finish, true);  // nothing since: no geometry at all
  EXPECT_EQ(rs::emptyReason(ri::fakeFrames().back()), "no geometry recorded");
}

TEST_F(MirrorTest, ArbVertexProgramFollowsEnablesListsAndAttribStacks) {
  constexpr uint32_t kVertexProgramArb = 0x8620;
  ctx->call(Op::Enable, {kVertexProgramArb});
  triangle();
  ctx->call(Op::PushAttrib, {kEnableBit});
  ctx->call(Op::Disable, {kVertexProgramArb});
  triangle();  // recorded
  ctx->call(Op::PopAttrib, {});
  triangle();  // the program again
  // Compiled (GL_COMPILE) draws count only when the list runs.
  ctx->newList(5, kCompile);
  triangle();
  ctx->endList();
  ctx->call(Op::CallList, {5});
  const rs::Stream& s = frame();
  EXPECT_EQ(s.vertexCount(), 3u);
  EXPECT_EQ(s.not_captured.draws[uint32_t(rs::NotCaptured::ArbVertexProgram)], 3u);
}

// --- the clear colour -----------------------------------------------------

namespace {
enum : uint32_t { kColorBufferBit = 0x4000, kDepthBufferBit = 0x100, kStencilBufferBit = 0x400 };
using Rgba = std::array<float, 4>;
}  // namespace

class ClearTest : public MirrorTest {
 protected:
  void clearColor(float r, float g, float b, float a) { ctx->call(Op::ClearColor, {u(r), u(g), u(b), u(a)}); }
  void clear(uint32_t mask) { ctx->call(Op::Clear, {mask}); }
};

TEST_F(ClearTest, ClearColorThenClearRecordsTheColour) {
  const rs::Stream& before = frame();
  EXPECT_FALSE(before.cleared);
  EXPECT_EQ(before.clear_color, (Rgba{0, 0, 0, 0}));

  clearColor(0.86f, 0.89f, 0.93f, 1);
  clear(kColorBufferBit | kDepthBufferBit);
  triangle();
  const rs::Stream s = frame();
  EXPECT_TRUE(s.cleared);
  EXPECT_EQ(s.clear_color, (Rgba{0.86f, 0.89f, 0.93f, 1}));

  // The next frame starts uncleared; the colour stays the context's state.
  triangle();
  const rs::Stream s2 = frame();
  EXPECT_FALSE(s2.cleared);
  EXPECT_EQ(s2.clear_color, (Rgba{0, 0, 0, 0}));
  clear(kColorBufferBit);
  const rs::Stream& s3 = frame();
  EXPECT_TRUE(s3.cleared);
  EXPECT_EQ(s3.clear_color, (Rgba{0.86f, 0.89f, 0.93f, 1}));
}

TEST_F(ClearTest, DefaultColourIsTransparentBlack) {
  clear(kColorBufferBit);
  const rs::Stream& s = frame();
  EXPECT_TRUE(s.cleared);
  EXPECT_EQ(s.clear_color, (Rgba{0, 0, 0, 0}));
}

TEST_F(ClearTest, OnlyTheFirstColourClearOfTheFrameCounts) {
  clearColor(0.25f, 0.5f, 0.75f, 1);
  clear(kColorBufferBit);
  triangle();
  clearColor(1, 0, 0, 1);
  clear(kColorBufferBit | kDepthBufferBit);
  triangle(2);
  const rs::Stream s = frame();
  EXPECT_TRUE(s.cleared);
  EXPECT_EQ(s.clear_color, (Rgba{0.25f, 0.5f, 0.75f, 1}));
  clear(kColorBufferBit);
  EXPECT_EQ(frame().clear_color, (Rgba{1, 0, 0, 1}));
}

TEST_F(ClearTest, ClearsWithoutTheColourBufferOrInvalidDoNotCount) {
  clearColor(0.5f, 0.5f, 0.5f, 1);
  clear(kDepthBufferBit | kStencilBufferBit);
  clear(kColorBufferBit | 0x1);  // an invalid bit: GL_INVALID_VALUE, nothing cleared
  ctx->call(Op::Begin, {kTriangles});
  clear(kColorBufferBit);  // inside glBegin/glEnd: GL_INVALID_OPERATION
  clearColor(1, 1, 1, 1);  // likewise
  ctx->call(Op::End, {});
  EXPECT_FALSE(frame().cleared);
  clear(kColorBufferBit);
  const rs::Stream& s = frame();
  EXPECT_TRUE(s.cleared);
  EXPECT_EQ(s.clear_color, (Rgba{0.5f, 0.5f, 0.5f, 1}));
}

TEST_F(ClearTest, ColourIsClampedToZeroOne) {
  clearColor(-1, 2, 0.5f, std::nanf(""));
  clear(kColorBufferBit);
  const rs::Stream& s = frame();
  EXPECT_EQ(s.clear_color, (Rgba{0, 1, 0.5f, 0}));
  EXPECT_FALSE(std::signbit(s.clear_color[0]));
  clearColor(-0.0f, 1e30f, -1e-30f, 1);
  clear(kColorBufferBit);
  const rs::Stream& t = frame();
  EXPECT_EQ(t.clear_color, (Rgba{0, 1, 0, 1}));
  EXPECT_FALSE(std::signbit(t.clear_color[0]));
}

TEST_F(ClearTest, ClearColorAndClearInDisplayListsReplayAtCallList) {
  ctx->newList(4, kCompile);
  clearColor(0.1f, 0.2f, 0.3f, 1);
  clear(kColorBufferBit | kDepthBufferBit);
  ctx->endList();
  ctx->newList(5, kCompile);
  clearColor(0.9f, 0.8f, 0.7f, 0.5f);  // only the colour
  ctx->endList();
  clear(kColorBufferBit);
  const rs::Stream& compiled = frame();
  EXPECT_TRUE(compiled.cleared);
  EXPECT_EQ(compiled.clear_color, (Rgba{0, 0, 0, 0})) << "GL_COMPILE changes no state";

  ctx->call(Op::CallList, {4});
  triangle();
  const rs::Stream s = frame();
  EXPECT_TRUE(s.cleared);
  EXPECT_EQ(s.clear_color, (Rgba{0.1f, 0.2f, 0.3f, 1}));

  ctx->call(Op::CallList, {5});
  clear(kColorBufferBit);
  EXPECT_EQ(frame().clear_color, (Rgba{0.9f, 0.8f, 0.7f, 0.5f}));

  // GL_COMPILE_AND_EXECUTE clears now, and again when called.
  ctx->newList(6, kCompileAndExecute);
  clearColor(0, 1, 0, 1);
  clear(kColorBufferBit);
  ctx->endList();
  const rs::Stream s6 = frame();
  EXPECT_TRUE(s6.cleared);
  EXPECT_EQ(s6.clear_color, (Rgba{0, 1, 0, 1}));
  clearColor(1, 1, 1, 1);
  ctx->call(Op::CallList, {6});
  EXPECT_EQ(frame().clear_color, (Rgba{0, 1, 0, 1}));
}

TEST_F(ClearTest, PopAttribRestoresTheColourWithTheColorBufferBit) {
  clearColor(0.25f, 0.25f, 0.25f, 1);
  ctx->call(Op::PushAttrib, {kColorBufferBit});
  clearColor(1, 0, 0, 1);
  ctx->call(Op::PopAttrib, {});
  clear(kColorBufferBit);
  EXPECT_EQ(frame().clear_color, (Rgba{0.25f, 0.25f, 0.25f, 1}));

  ctx->call(Op::PushAttrib, {kEnableBit | kLightingBit});  // not the colour buffer group
  clearColor(0, 0, 1, 1);
  ctx->call(Op::PopAttrib, {});
  clear(kColorBufferBit);
  EXPECT_EQ(frame().clear_color, (Rgba{0, 0, 1, 1}));

  // Inside a display list too.
  ctx->newList(8, kCompile);
  ctx->call(Op::PushAttrib, {kColorBufferBit});
  clearColor(0, 1, 1, 1);
  clear(kColorBufferBit);
  ctx->call(Op::PopAttrib, {});
  ctx->endList();
  ctx->call(Op::CallList, {8});
  EXPECT_EQ(frame().clear_color, (Rgba{0, 1, 1, 1}));
  clear(kColorBufferBit);
  EXPECT_EQ(frame().clear_color, (Rgba{0, 0, 1, 1})) << "the list's colour was popped";
}

TEST_F(ClearTest, ColourIsPerContext) {
  auto other = std::make_unique<ri::Context>(2, ctx->share(), ri::Context::Api::OSMesa);
  other->initDrawable(0, 0, 64, 48, true);
  clearColor(0.1f, 0.1f, 0.3f, 1);
  other->call(Op::ClearColor, {u(0.3f), u(0.1f), u(0.1f), u(1)});
  other->call(Op::Clear, {kColorBufferBit});
  clear(kColorBufferBit);
  other->endFrame(rs::FrameEnd::Finish, true);
  const rs::Stream& s = frame();
  ASSERT_EQ(ri::fakeFrames().size(), 2u);
  EXPECT_EQ(ri::fakeFrames()[0].context, 2u);
  EXPECT_EQ(ri::fakeFrames()[0].clear_color, (Rgba{0.3f, 0.1f, 0.1f, 1}));
  EXPECT_EQ(s.context, 1u);
  EXPECT_EQ(s.clear_color, (Rgba{0.1f, 0.1f, 0.3f, 1}));
}

TEST_F(ClearTest, AClearBetweenAReadAndTheSwapIsNotTheNextFrames) {
  clearColor(0.5f, 0, 0, 1);
  clear(kColorBufferBit);
  triangle();
  ctx->endFrame(rs::FrameEnd::ReadPixels, false);  // the frame, read back
  ASSERT_EQ(ri::fakeFrames().size(), 1u);
  EXPECT_TRUE(ri::fakeFrames()[0].cleared);
  clear(kColorBufferBit);
  ctx->endFrame(rs::FrameEnd::SwapBuffers, true);  // no empty frame after the read
  EXPECT_EQ(ri::fakeFrames().size(), 1u);
  triangle();
  EXPECT_FALSE(frame().cleared);
}

TEST_F(ClearTest, AnEmptyFrameThatDoesNotEndKeepsItsClear) {
  // glFinish (or a read) with nothing drawn does not end the frame.
  clearColor(0, 0.5f, 0, 1);
  clear(kColorBufferBit);
  ctx->endFrame(rs::FrameEnd::Finish, false);
  EXPECT_TRUE(ri::fakeFrames().empty());
  clearColor(1, 1, 1, 1);
  triangle();
  const rs::Stream& s = frame();
  EXPECT_TRUE(s.cleared);
  EXPECT_EQ(s.clear_color, (Rgba{0, 0.5f, 0, 1}));
}

TEST_F(ClearTest, NothingRecordedWhileNotRecording) {
  ri::g_fake_recording = false;
  clearColor(0.5f, 0.5f, 0.5f, 1);  // state is still followed
  clear(kColorBufferBit);
  ri::g_fake_recording = true;
  triangle();
  EXPECT_FALSE(frame().cleared);
  clear(kColorBufferBit);
  EXPECT_EQ(frame().clear_color, (Rgba{0.5f, 0.5f, 0.5f, 1}));
}
