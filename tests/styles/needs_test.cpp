// The needs a style's passes imply (deriveNeeds), through loadStyle for
// typical styles and directly on hand-built Styles.
#include <gtest/gtest.h>

#include "scene/frame.h"
#include "shaders/frame_layout.h"
#include "style_testing.h"

namespace restyle::styles {
namespace {

using namespace restyle::scene;
using testing::StyleDir;

const std::string kHead = "name = \"t\"\ndescription = \"A test.\"\n";
const std::string kFill = "[[pass]]\nname = \"fill\"\nvertex = \"a.vert\"\nfragment = \"a.frag\"\n";
std::string edgesPass(const std::string& edges, const std::string& extra = "") {
  return "[[pass]]\nname = \"ink\"\nsource = \"edges\"\nvertex = \"edge.vert\"\ngeometry = \"edge.geom\"\n"
         "fragment = \"edge.frag\"\nedges = " +
         edges + "\n" + extra;
}

constexpr uint32_t kTriangleNeeds = kNeedLocations | kNeedVertexNormals | kNeedFaceNormals;

class NeedsTest : public ::testing::Test {
 protected:
  uint32_t needsOf(const std::string& text) {
    const std::string file = dir_.write("s.toml", text);
    Style s;
    LoadError e;
    EXPECT_TRUE(loadStyle(file, {}, s, e)) << e.str();
    EXPECT_EQ(s.needs, closeNeeds(s.needs));  // closed
    return s.needs;
  }
  StyleDir dir_;
};

TEST_F(NeedsTest, FillOnlyBuildsNoEdges) {
  const uint32_t n = needsOf(kHead + kFill);
  EXPECT_EQ(n, kTriangleNeeds);
  EXPECT_FALSE(n & kNeedEdges);
}

TEST_F(NeedsTest, ToonWithCpuSilhouettes) {
  const uint32_t n = needsOf(kHead + kFill + edgesPass("[\"silhouette\"]"));
  EXPECT_EQ(n, kTriangleNeeds | kNeedEdges | kNeedSilhouettes);
}

TEST_F(NeedsTest, GpuClassifiedSilhouettesNeedOnlyFaceNormals) {
  const uint32_t n = needsOf(kHead + kFill + edgesPass("[\"silhouette\"]", "classify = \"gpu\"\n"));
  EXPECT_EQ(n, kTriangleNeeds | kNeedEdges);
  EXPECT_FALSE(n & kNeedSilhouettes);
}

TEST_F(NeedsTest, CreaseFilterNeedsCreases) {
  EXPECT_EQ(needsOf(kHead + edgesPass("[\"crease\"]")), kNeedLocations | kNeedEdges | kNeedFaceNormals | kNeedCreases);
  // With gpu classification creases still come from the CPU.
  EXPECT_EQ(needsOf(kHead + edgesPass("[\"silhouette\", \"crease\"]", "classify = \"gpu\"\n")),
            kNeedLocations | kNeedEdges | kNeedFaceNormals | kNeedCreases);
}

TEST_F(NeedsTest, OtherEdgeKindsNeedOnlyEdges) {
  EXPECT_EQ(needsOf(kHead + edgesPass("[\"boundary\", \"nonmanifold\", \"drawn\"]")),
            kNeedLocations | kNeedEdges | kNeedFaceNormals);
  EXPECT_EQ(needsOf(kHead + edgesPass("\"all\"")), kNeedLocations | kNeedEdges | kNeedFaceNormals);
}

TEST_F(NeedsTest, FileNeedsAreAddedAndClosed) {
  EXPECT_EQ(needsOf(kHead + "needs = [\"smooth_normals\", \"screen\"]\n" + kFill),
            kTriangleNeeds | kNeedSmoothNormals | kNeedScreen);
  // silhouettes imply edges and face normals (closeNeeds), even with only a
  // full-screen pass.
  EXPECT_EQ(needsOf(kHead + "needs = [\"silhouettes\"]\n[[pass]]\nname = \"p\"\nsource = \"fullscreen\"\n"
                            "fragment = \"post.frag\"\n"),
            kNeedLocations | kNeedEdges | kNeedFaceNormals | kNeedSilhouettes);
  EXPECT_EQ(needsOf(kHead + "needs = [\"all\"]\n" + kFill), uint32_t(kNeedAll));
}

TEST(DeriveNeedsTest, HandBuiltStyles) {
  Style s;
  EXPECT_EQ(deriveNeeds(s, 0), uint32_t(kNeedLocations));
  EXPECT_EQ(deriveNeeds(s, kNeedObjects), kNeedLocations | kNeedObjects);
  Pass lines;
  lines.source = Source::Lines;
  Pass points;
  points.source = Source::Points;
  s.passes = {lines, points};
  EXPECT_EQ(deriveNeeds(s, 0), kTriangleNeeds);
  Pass edges;
  edges.source = Source::Edges;
  edges.edge_filter = RS_EDGE_SILHOUETTE | RS_EDGE_CREASE;
  s.passes = {edges};
  EXPECT_EQ(deriveNeeds(s, 0), kNeedLocations | kNeedEdges | kNeedFaceNormals | kNeedSilhouettes | kNeedCreases);
  s.passes[0].classify_gpu = true;
  EXPECT_EQ(deriveNeeds(s, 0), kNeedLocations | kNeedEdges | kNeedFaceNormals | kNeedCreases);
}

}  // namespace
}  // namespace restyle::styles
