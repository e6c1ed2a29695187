// Tests of the plain-data Stream (scene/stream.h): vertex layouts, statistics
// and validation of every kind of reference a batch makes.
#include "scene/stream.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <string>

namespace restyle::scene {
namespace {

// ---------------------------------------------------------------------------
// layoutOf

void expectLayout(uint32_t attribs, uint32_t stride, int32_t normal, int32_t color, int32_t secondary,
                  int32_t edge, std::array<int32_t, kMaxTexUnits> tex) {
  SCOPED_TRACE("attribs " + std::to_string(attribs));
  const VertexLayout l = layoutOf(attribs);
  EXPECT_EQ(l.stride, stride);
  EXPECT_EQ(l.normal, normal);
  EXPECT_EQ(l.color, color);
  EXPECT_EQ(l.secondary_color, secondary);
  EXPECT_EQ(l.edge_flag, edge);
  for (uint32_t u = 0; u < kMaxTexUnits; ++u) EXPECT_EQ(l.texcoord[u], tex[u]) << "texture unit " << u;
}

constexpr std::array<int32_t, kMaxTexUnits> kNoTex{-1, -1, -1, -1, -1, -1, -1, -1};

TEST(LayoutOf, PositionOnly) { expectLayout(0, 4, -1, -1, -1, -1, kNoTex); }

TEST(LayoutOf, SingleAttributes) {
  expectLayout(kAttribNormal, 7, 4, -1, -1, -1, kNoTex);
  expectLayout(kAttribColor, 8, -1, 4, -1, -1, kNoTex);
  expectLayout(kAttribSecondaryColor, 7, -1, -1, 4, -1, kNoTex);
  expectLayout(kAttribEdgeFlag, 5, -1, -1, -1, 4, kNoTex);
  expectLayout(kAttribTexCoord0, 8, -1, -1, -1, -1, {4, -1, -1, -1, -1, -1, -1, -1});
  expectLayout(attribTexCoord(7), 8, -1, -1, -1, -1, {-1, -1, -1, -1, -1, -1, -1, 4});
}

TEST(LayoutOf, NormalAndColor) { expectLayout(kAttribNormal | kAttribColor, 11, 4, 7, -1, -1, kNoTex); }

TEST(LayoutOf, AllButTextures) {
  expectLayout(kAttribNormal | kAttribColor | kAttribSecondaryColor | kAttribEdgeFlag, 15, 4, 7, 11, 14, kNoTex);
}

TEST(LayoutOf, ColorAndTexUnit3) {
  expectLayout(kAttribColor | attribTexCoord(3), 12, -1, 4, -1, -1, {-1, -1, -1, 8, -1, -1, -1, -1});
}

TEST(LayoutOf, EdgeFlagAndSparseTexUnits) {
  expectLayout(kAttribEdgeFlag | attribTexCoord(1) | attribTexCoord(5), 13, -1, -1, -1, 4,
               {-1, 5, -1, -1, -1, 9, -1, -1});
}

TEST(LayoutOf, NormalSecondaryTex0Tex2) {
  expectLayout(kAttribNormal | kAttribSecondaryColor | attribTexCoord(0) | attribTexCoord(2), 18, 4, -1, 7, -1,
               {10, -1, 14, -1, -1, -1, -1, -1});
}

TEST(LayoutOf, Everything) {
  expectLayout(kAttribAllMask, 47, 4, 7, 11, 14, {15, 19, 23, 27, 31, 35, 39, 43});
  EXPECT_EQ(kAttribTexCoordMask, attribTexCoord(0) | attribTexCoord(1) | attribTexCoord(2) | attribTexCoord(3) |
                                     attribTexCoord(4) | attribTexCoord(5) | attribTexCoord(6) | attribTexCoord(7));
}

// ---------------------------------------------------------------------------
// A small valid stream: a triangle batch (normals + colours, 4 vertices, a
// quad as 2 triangles), a lines batch (3 vertices, 2 segments) and a points
// batch (colours, 3 vertices), two transforms and two states.

Transform makeTransform(float tx, float proj_scale) {
  Transform t;
  for (int i = 0; i < 4; ++i) t.modelview[i * 5] = t.projection[i * 5] = 1.0f;
  t.modelview[12] = tx;
  t.projection[0] = proj_scale;
  t.viewport = {0, 0, 640, 480};
  return t;
}

Stream makeStream() {
  Stream s;
  s.frame = 3;
  s.context = 1;
  s.transforms = {makeTransform(0.0f, 1.0f), makeTransform(2.0f, 1.0f)};
  RenderState lit;
  lit.enables = kEnableLighting | kEnableDepthTest;
  lit.light_enables = 1;
  s.states = {RenderState{}, lit};

  Batch tri;
  tri.primitive = Primitive::Triangles;
  tri.attribs = kAttribNormal | kAttribColor;
  tri.vertex_count = 4;
  tri.index_count = 6;
  tri.data_offset = 0;
  tri.index_offset = 0;
  tri.transform = 0;
  tri.state = 1;
  tri.source = {SourceKind::DisplayList, 5, 1};

  Batch lines;
  lines.primitive = Primitive::Lines;
  lines.attribs = 0;
  lines.vertex_count = 3;
  lines.index_count = 4;
  lines.data_offset = 4 * 11;
  lines.index_offset = 6;
  lines.transform = 1;
  lines.state = 0;
  lines.source = {SourceKind::Immediate, 0, 0};

  Batch points;
  points.primitive = Primitive::Points;
  points.attribs = kAttribColor;
  points.vertex_count = 3;
  points.index_count = 3;
  points.data_offset = 4 * 11 + 3 * 4;
  points.index_offset = 10;
  points.transform = 1;
  points.state = 1;
  points.source = {SourceKind::BufferObject, 9, 2};

  s.batches = {tri, lines, points};
  s.data.resize(4 * 11 + 3 * 4 + 3 * 8);
  for (size_t i = 0; i < s.data.size(); ++i) s.data[i] = float(i) * 0.5f;
  s.indices = {0, 1, 2, 0, 2, 3, /*lines*/ 0, 1, 1, 2, /*points*/ 2, 1, 0};
  return s;
}

// ---------------------------------------------------------------------------
// Stream basics

TEST(Stream, VertexCountAndAccessors) {
  const Stream s = makeStream();
  EXPECT_EQ(s.vertexCount(), 10u);
  EXPECT_EQ(s.vertices(s.batches[1]), s.data.data() + 44);
  EXPECT_EQ(s.batchIndices(s.batches[2]), s.indices.data() + 10);
  EXPECT_EQ(s.batchIndices(s.batches[2])[0], 2u);
}

TEST(Stream, ClearEmptiesButKeepsCapacity) {
  Stream s = makeStream();
  s.end = FrameEnd::Finish;
  const size_t data_cap = s.data.capacity(), index_cap = s.indices.capacity();
  const size_t batch_cap = s.batches.capacity();
  s.clear();
  EXPECT_EQ(s.frame, 0u);
  EXPECT_EQ(s.context, 0u);
  EXPECT_EQ(s.end, FrameEnd::SwapBuffers);
  EXPECT_TRUE(s.batches.empty());
  EXPECT_TRUE(s.transforms.empty());
  EXPECT_TRUE(s.states.empty());
  EXPECT_TRUE(s.data.empty());
  EXPECT_TRUE(s.indices.empty());
  EXPECT_EQ(s.data.capacity(), data_cap);
  EXPECT_EQ(s.indices.capacity(), index_cap);
  EXPECT_EQ(s.batches.capacity(), batch_cap);
  EXPECT_EQ(s.vertexCount(), 0u);
}

TEST(Stream, Names) {
  EXPECT_STREQ(primitiveName(Primitive::Points), "points");
  EXPECT_STREQ(primitiveName(Primitive::Lines), "lines");
  EXPECT_STREQ(primitiveName(Primitive::Triangles), "triangles");
  EXPECT_STREQ(primitiveName(Primitive(9)), "?");
  EXPECT_STREQ(sourceKindName(SourceKind::Immediate), "immediate");
  EXPECT_STREQ(sourceKindName(SourceKind::ClientArray), "client_array");
  EXPECT_STREQ(sourceKindName(SourceKind::BufferObject), "buffer_object");
  EXPECT_STREQ(sourceKindName(SourceKind::DisplayList), "display_list");
  EXPECT_STREQ(sourceKindName(SourceKind(9)), "?");
  EXPECT_STREQ(frameEndName(FrameEnd::SwapBuffers), "swap");
  EXPECT_STREQ(frameEndName(FrameEnd::ReadPixels), "readpixels");
  EXPECT_STREQ(frameEndName(FrameEnd::CopyPixels), "copypixels");
  EXPECT_STREQ(frameEndName(FrameEnd::CopyTexImage), "copyteximage");
  EXPECT_STREQ(frameEndName(FrameEnd::Finish), "finish");
  EXPECT_STREQ(frameEndName(FrameEnd::Exit), "exit");
  EXPECT_STREQ(frameEndName(FrameEnd(kFrameEndCount)), "?");
}

// ---------------------------------------------------------------------------
// statsOf

TEST(StatsOf, EmptyStream) {
  const StreamStats st = statsOf(Stream{});
  EXPECT_EQ(st.batches, 0u);
  EXPECT_EQ(st.vertices, 0u);
  EXPECT_EQ(st.primitives, (std::array<uint64_t, kPrimitiveCount>{0, 0, 0}));
  EXPECT_EQ(st.batches_by_source, (std::array<uint64_t, kSourceKindCount>{0, 0, 0, 0}));
  EXPECT_EQ(st.distinct_transforms, 0u);
  EXPECT_EQ(st.distinct_modelviews, 0u);
  EXPECT_EQ(st.distinct_states, 0u);
}

TEST(StatsOf, CountsPrimitivesByKind) {
  const StreamStats st = statsOf(makeStream());
  EXPECT_EQ(st.batches, 3u);
  EXPECT_EQ(st.vertices, 10u);
  EXPECT_EQ(st.primitives[uint32_t(Primitive::Points)], 3u);
  EXPECT_EQ(st.primitives[uint32_t(Primitive::Lines)], 2u);
  EXPECT_EQ(st.primitives[uint32_t(Primitive::Triangles)], 2u);
  EXPECT_EQ(st.batches_by_source[uint32_t(SourceKind::Immediate)], 1u);
  EXPECT_EQ(st.batches_by_source[uint32_t(SourceKind::ClientArray)], 0u);
  EXPECT_EQ(st.batches_by_source[uint32_t(SourceKind::BufferObject)], 1u);
  EXPECT_EQ(st.batches_by_source[uint32_t(SourceKind::DisplayList)], 1u);
  EXPECT_EQ(st.distinct_transforms, 2u);
  EXPECT_EQ(st.distinct_modelviews, 2u);
  EXPECT_EQ(st.distinct_states, 2u);
}

TEST(StatsOf, DistinctModelviewsIgnoreProjection) {
  Stream s = makeStream();
  // Same modelview, different projections: two transforms, one modelview.
  s.transforms = {makeTransform(1.0f, 1.0f), makeTransform(1.0f, 3.0f)};
  StreamStats st = statsOf(s);
  EXPECT_EQ(st.distinct_transforms, 2u);
  EXPECT_EQ(st.distinct_modelviews, 1u);

  // Identical transforms count once, and so do identical states.
  s.transforms = {makeTransform(1.0f, 1.0f), makeTransform(1.0f, 1.0f)};
  s.states = {RenderState{}, RenderState{}};
  st = statsOf(s);
  EXPECT_EQ(st.distinct_transforms, 1u);
  EXPECT_EQ(st.distinct_modelviews, 1u);
  EXPECT_EQ(st.distinct_states, 1u);
}

TEST(StatsOf, OnlyReferencedTransformsAndStatesCount) {
  Stream s = makeStream();
  s.transforms.push_back(makeTransform(7.0f, 7.0f));  // never referenced
  RenderState unused;
  unused.line_width = 4;
  s.states.push_back(unused);
  for (Batch& b : s.batches) { b.transform = 1; b.state = 0; }
  const StreamStats st = statsOf(s);
  EXPECT_EQ(st.distinct_transforms, 1u);
  EXPECT_EQ(st.distinct_modelviews, 1u);
  EXPECT_EQ(st.distinct_states, 1u);
}

TEST(StatsOf, RoundsDownPartialPrimitives) {
  Stream s = makeStream();
  s.batches[0].index_count = 5;  // not valid, but statsOf still counts whole triangles
  s.batches[1].index_count = 3;
  const StreamStats st = statsOf(s);
  EXPECT_EQ(st.primitives[uint32_t(Primitive::Triangles)], 1u);
  EXPECT_EQ(st.primitives[uint32_t(Primitive::Lines)], 1u);
}

TEST(StatsOf, ToleratesUnvalidatedStream) {
  // Out-of-range references and kinds are skipped, not indexed.
  Stream s = makeStream();
  s.batches[0].transform = 99;
  s.batches[0].state = 99;
  s.batches[1].primitive = Primitive(200);
  s.batches[2].source.kind = SourceKind(200);
  const StreamStats st = statsOf(s);
  EXPECT_EQ(st.batches, 3u);
  EXPECT_EQ(st.primitives[uint32_t(Primitive::Triangles)], 2u);
  EXPECT_EQ(st.primitives[uint32_t(Primitive::Lines)], 0u);
  EXPECT_EQ(st.primitives[uint32_t(Primitive::Points)], 3u);
  EXPECT_EQ(st.batches_by_source[uint32_t(SourceKind::DisplayList)], 1u);
  EXPECT_EQ(st.batches_by_source[uint32_t(SourceKind::BufferObject)], 0u);
  EXPECT_EQ(st.distinct_transforms, 1u);
  EXPECT_EQ(st.distinct_states, 2u);
}

// ---------------------------------------------------------------------------
// validate

void expectProblem(const Stream& s, const std::string& batch_prefix, const std::string& what) {
  const std::string why = validate(s);
  EXPECT_FALSE(why.empty());
  EXPECT_EQ(why.rfind(batch_prefix, 0), 0u) << why;
  EXPECT_NE(why.find(what), std::string::npos) << why;
}

TEST(Validate, AcceptsValidStreams) {
  EXPECT_EQ(validate(Stream{}), "");
  EXPECT_EQ(validate(makeStream()), "");
  Stream s = makeStream();
  // Empty batches and batches whose data ends exactly at the end of the pool.
  Batch empty;
  empty.data_offset = s.data.size();
  empty.index_offset = s.indices.size();
  s.batches.push_back(empty);
  EXPECT_EQ(validate(s), "");
  // Points take any index count; lines any even count.
  s.batches[2].index_count = 1;
  s.batches[1].index_count = 2;
  EXPECT_EQ(validate(s), "");
}

TEST(Validate, IndexPastVertices) {
  Stream s = makeStream();
  s.indices[7] = 3;  // lines batch has 3 vertices: 0..2
  expectProblem(s, "batch 1: ", "index 3 past the batch's vertices");
  s = makeStream();
  s.indices[0] = 0xffffffffu;
  expectProblem(s, "batch 0: ", "past the batch's vertices");
  s = makeStream();
  s.batches[2].vertex_count = 2;  // points index vertex 2
  expectProblem(s, "batch 2: ", "index 2 past the batch's vertices");
}

TEST(Validate, TransformOutOfRange) {
  Stream s = makeStream();
  s.batches[1].transform = 2;
  expectProblem(s, "batch 1: ", "transform index out of range");
  s = makeStream();
  s.transforms.clear();
  expectProblem(s, "batch 0: ", "transform index out of range");
  s = makeStream();
  s.batches[2].transform = 0xffffffffu;
  expectProblem(s, "batch 2: ", "transform index out of range");
}

TEST(Validate, StateOutOfRange) {
  Stream s = makeStream();
  s.batches[0].state = 2;
  expectProblem(s, "batch 0: ", "state index out of range");
  s = makeStream();
  s.states.pop_back();
  expectProblem(s, "batch 0: ", "state index out of range");  // batch 0 uses state 1
}

TEST(Validate, VertexDataOutOfRange) {
  Stream s = makeStream();
  s.batches[2].vertex_count = 4;  // one vertex past the end of the pool
  expectProblem(s, "batch 2: ", "vertex data out of range");
  s = makeStream();
  s.batches[2].data_offset += 1;
  expectProblem(s, "batch 2: ", "vertex data out of range");
  s = makeStream();
  s.batches[1].data_offset = s.data.size() + 1;
  expectProblem(s, "batch 1: ", "vertex data out of range");
  s = makeStream();
  s.batches[1].data_offset = std::numeric_limits<uint64_t>::max();  // no wrap-around
  expectProblem(s, "batch 1: ", "vertex data out of range");
  s = makeStream();
  s.batches[0].attribs |= attribTexCoord(0);  // wider stride: 4 * 15 floats do not fit
  s.batches[1].data_offset = s.batches[2].data_offset = 0;
  s.data.resize(4 * 11);
  expectProblem(s, "batch 0: ", "vertex data out of range");
  s = makeStream();
  s.batches[0].vertex_count = 0xffffffffu;  // vertex_count * stride needs 64 bits
  expectProblem(s, "batch 0: ", "vertex data out of range");
}

TEST(Validate, IndicesOutOfRange) {
  Stream s = makeStream();
  s.batches[2].index_offset = 11;  // 3 indices from 11 run past 13
  expectProblem(s, "batch 2: ", "indices out of range");
  s = makeStream();
  s.batches[2].index_count = 4;
  expectProblem(s, "batch 2: ", "indices out of range");
  s = makeStream();
  s.batches[1].index_offset = std::numeric_limits<uint64_t>::max();
  expectProblem(s, "batch 1: ", "indices out of range");
  s = makeStream();
  s.batches[0].index_count = 0xfffffffcu;  // multiple of 3, far past the pool
  expectProblem(s, "batch 0: ", "indices out of range");
}

TEST(Validate, IndexCountNotMultipleOfPrimitiveSize) {
  Stream s = makeStream();
  s.batches[0].index_count = 5;
  expectProblem(s, "batch 0: ", "not a multiple of the primitive size");
  s.batches[0].index_count = 4;
  expectProblem(s, "batch 0: ", "not a multiple of the primitive size");
  s = makeStream();
  s.batches[1].index_count = 3;  // lines need pairs
  expectProblem(s, "batch 1: ", "not a multiple of the primitive size");
}

TEST(Validate, BadKindsAndAttributeBits) {
  Stream s = makeStream();
  s.batches[1].primitive = Primitive(kPrimitiveCount);
  expectProblem(s, "batch 1: ", "bad primitive kind");
  s = makeStream();
  s.batches[2].source.kind = SourceKind(kSourceKindCount);
  expectProblem(s, "batch 2: ", "bad source kind");
  s = makeStream();
  s.batches[0].attribs |= 1u << 12;
  expectProblem(s, "batch 0: ", "unknown attribute bits");
}

TEST(Validate, BadFrameEnd) {
  Stream s = makeStream();
  s.end = FrameEnd::Exit;
  EXPECT_EQ(validate(s), "");
  s.end = FrameEnd(kFrameEndCount);
  EXPECT_EQ(validate(s), "bad frame end reason 6");
  s.end = FrameEnd(255);
  EXPECT_EQ(validate(s), "bad frame end reason 255");
}

// Many batches sharing large index ranges: past a budget (a few times the
// index count) validate() takes each range's largest index from a table of
// block maxima instead of scanning it again (a crafted file would otherwise
// cost batches x indices). The answers must be exactly those of a scan. The
// fillers (kFillers x kFillerLength indices, far more than the budget) leave
// less than kFillerLength of it, so that the last batch, when longer, takes
// the table's path.
struct SharedRanges {
  static constexpr uint32_t kIndices = 100000, kMaxIndex = 50000, kFillers = 400, kFillerLength = 4096;
  Stream s;
  explicit SharedRanges(uint32_t seed) {
    std::mt19937 rng(seed);
    s.transforms.resize(1);
    s.states.resize(1);
    s.data.resize(4 * (kMaxIndex + 1), 0.0f);
    s.indices.resize(kIndices);
    for (uint32_t& i : s.indices) i = rng() % kMaxIndex;
    const uint32_t top = *std::max_element(s.indices.begin(), s.indices.end());
    for (uint32_t k = 0; k < kFillers; ++k) s.batches.push_back(points(0, kFillerLength, top + 1));
    s.batches.push_back(points(0, 0, 0));
  }
  static Batch points(uint64_t from, uint32_t count, uint32_t vertices) {
    Batch b;
    b.primitive = Primitive::Points;
    b.vertex_count = vertices;
    b.index_offset = from;
    b.index_count = count;
    return b;
  }
  Batch& last() { return s.batches.back(); }
};

TEST(Validate, SharedIndexRangesMatchAScan) {
  SharedRanges r(7);
  ASSERT_EQ(validate(r.s), "");
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    // Lengths from 1 to the whole pool, spread over every scale, most
    // longer than the fillers.
    const uint32_t scale = trial < 20 ? rng() % 12 : 12 + rng() % 5;
    const uint32_t len = std::min<uint32_t>(SharedRanges::kIndices, 1u + (rng() % (2u << scale)));
    const uint64_t from = rng() % (SharedRanges::kIndices - len + 1);
    const uint32_t top = *std::max_element(r.s.indices.begin() + from, r.s.indices.begin() + from + len);
    SCOPED_TRACE("range " + std::to_string(from) + " + " + std::to_string(len));
    r.last() = SharedRanges::points(from, len, top + 1);
    EXPECT_EQ(validate(r.s), "");
    r.last().vertex_count = top;
    EXPECT_EQ(validate(r.s), "batch 400: index " + std::to_string(top) + " past the batch's vertices");
    if (::testing::Test::HasFailure()) break;
  }
}

TEST(Validate, SharedIndexRangesBadIndexAtEveryPart) {
  // One index past the vertices at the start, in the partial first block,
  // in the whole blocks, in the partial last block and at the end of the
  // last batch's range; just outside the range it does not count.
  const uint64_t from = 50037, to = SharedRanges::kIndices - 51;
  for (uint64_t at : {from - 1, from, from + 1, from + 700, uint64_t(75000), to - 300, to - 1, to}) {
    SCOPED_TRACE("bad index at " + std::to_string(at));
    SharedRanges r(3);
    for (uint32_t& i : r.s.indices) i %= 5;
    for (uint32_t k = 0; k < SharedRanges::kFillers; ++k) r.s.batches[k].vertex_count = 5;
    r.last() = SharedRanges::points(from, uint32_t(to - from), 5);
    r.s.indices[at] = 9;
    if (at < from || at >= to)
      EXPECT_EQ(validate(r.s), "");
    else
      EXPECT_EQ(validate(r.s), "batch 400: index 9 past the batch's vertices");
  }
}

TEST(Validate, ManyBatchesOverOneLargeRange) {
  // 3000 batches x 300000 shared indices: 9e8 comparisons if each range
  // were scanned, a few million with the block table.
  Stream s;
  s.transforms.resize(1);
  s.states.resize(1);
  s.data.resize(4 * 5, 0.0f);
  s.indices.resize(300000);
  for (size_t i = 0; i < s.indices.size(); ++i) s.indices[i] = uint32_t(i % 5);
  s.batches.assign(3000, SharedRanges::points(0, 300000, 5));
  EXPECT_EQ(validate(s), "");
  s.batches.back().vertex_count = 4;
  EXPECT_EQ(validate(s), "batch 2999: index 4 past the batch's vertices");
}

TEST(Validate, ReportsFirstBadBatch) {
  Stream s = makeStream();
  s.batches[2].state = 5;
  s.batches[1].transform = 5;
  expectProblem(s, "batch 1: ", "transform index out of range");
}

}  // namespace
}  // namespace restyle::scene
