// Helpers for the Frame tests (scene/frame.h): matrices, hand-built meshes,
// Streams put together batch by batch, an invariant checker of our own on
// top of checkFrame(), comparisons between Frames and a brute-force
// reference for welding, edges, facing, silhouettes, creases and normals.
//
// No gtest here: the build fuzz target (tests/fuzz/build_fuzz.cpp) uses the
// checker too.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "scene/frame.h"
#include "scene/stream.h"

namespace restyle::scene::testing {

// ---------------------------------------------------------------------------
// Matrices: column-major like GL, composed in double and rounded once.

using Mat4 = std::array<float, 16>;
using Vec3 = std::array<double, 3>;
using Vec4 = std::array<double, 4>;

Mat4 identity();
Mat4 translate(double x, double y, double z);
Mat4 scale(double x, double y, double z);
Mat4 rotate(double degrees, double x, double y, double z);  // about an axis through the origin
Mat4 perspective(double fovy_degrees, double aspect, double near, double far);  // gluPerspective
Mat4 frustum(double l, double r, double b, double t, double near, double far);  // glFrustum
Mat4 ortho(double l, double r, double b, double t, double near, double far);    // glOrtho
Mat4 operator*(const Mat4& a, const Mat4& b);
Vec4 apply(const Mat4& m, const Vec4& p);  // in double
double det3(const Mat4& m);                // of the upper 3x3

Vec3 sub(const Vec3& a, const Vec3& b);
Vec3 add(const Vec3& a, const Vec3& b);
Vec3 mul(const Vec3& a, double s);
Vec3 cross(const Vec3& a, const Vec3& b);
double dot(const Vec3& a, const Vec3& b);
double norm(const Vec3& a);
Vec3 normalized(const Vec3& a);  // zero stays zero
template <class T>
Vec3 v3(const T& a) { return {double(a[0]), double(a[1]), double(a[2])}; }
double angleBetween(const Vec3& a, const Vec3& b);  // atan2 form, radians

// ---------------------------------------------------------------------------
// Meshes, in object space. Attributes are either empty or one per position.

struct Mesh {
  std::vector<std::array<float, 3>> positions;
  std::vector<float> w;                      // empty: w = 1
  std::vector<std::array<float, 3>> normals;
  std::vector<std::array<float, 4>> colors;
  std::vector<std::array<float, 4>> texcoords;
  std::vector<uint32_t> triangles;           // 3 indices per triangle
  std::vector<uint32_t> lines;               // 2 per segment
  std::vector<uint32_t> points;              // 1 per point

  size_t triangleCount() const { return triangles.size() / 3; }
  uint32_t attribs() const;
  // Appends a polygon (as a fan, the way GL decomposes quads and polygons).
  void addPolygon(std::initializer_list<uint32_t> corners);
  uint32_t addPosition(double x, double y, double z);
};

// The unit square [-1,1]^2 at z = 0, counter-clockwise seen from +z, as two
// triangles (0 1 2) (0 2 3): corners (-1,-1) (1,-1) (1,1) (-1,1).
Mesh quad();
// The cube [-1,1]^3, 8 positions, 12 triangles wound outwards (CCW seen
// from outside), each face a quad fanned from its first corner.
Mesh cube();
// The same cube with one colour (and normal) per face: 24 positions.
Mesh coloredCube();
// Icosahedron subdivided `subdiv` times, projected to the sphere of radius r:
// 10*4^s+2 positions, 20*4^s triangles, wound outwards; radial normals.
Mesh icosphere(int subdiv, double r = 1.0);
// n x m torus (major radius R, minor r) in the xy plane: n*m positions, 2*n*m triangles.
Mesh torus(int n, int m, double R = 1.0, double r = 0.35);
// An open grid of nx x ny cells over [-1,1]^2 at z = 0, facing +z, two triangles per cell.
Mesh grid(int nx, int ny);
// The grid with heights z = amp * sin(3x) * cos(2y): folds, so it has silhouettes.
Mesh heightfield(int nx, int ny, double amp);
// A closed cylinder (n sides, radius 1, z in [-1,1]) with fanned caps.
Mesh cylinder(int n);
// One triangle per corner (no shared vertices): positions and attributes duplicated.
Mesh soup(const Mesh& m);
// Applies m to the positions (and the inverse transpose to the normals).
Mesh transformed(const Mesh& mesh, const Mat4& m);
// Reverses triangle t's winding.
void flipTriangle(Mesh& m, size_t t);

// ---------------------------------------------------------------------------
// Streams.

struct View {
  Mat4 projection;
  std::array<int32_t, 4> viewport{0, 0, 640, 480};
  std::array<float, 2> depth_range{0.0f, 1.0f};
};
View perspectiveView(double near = 0.1, double far = 100.0, double fovy = 60.0);
View orthoView(double half = 4.0, double near = -100.0, double far = 100.0);

// Builds a Stream batch by batch. Transforms are shared when equal.
class StreamBuilder {
 public:
  explicit StreamBuilder(const View& v = perspectiveView()) : view(v) {}
  View view;
  Stream stream;

  uint32_t transform(const Mat4& modelview);                  // under `view`
  uint32_t transform(const Mat4& modelview, const View& v);
  uint32_t state(const RenderState& st);

  // One batch of each kind the mesh has (triangles, then lines, then
  // points), all under the same transform; returns the first batch's index.
  uint32_t add(const Mesh& m, const Mat4& modelview, Source source = {}, uint32_t state = 0);
  uint32_t addTriangles(const Mesh& m, const Mat4& modelview, Source source = {}, uint32_t state = 0);
  // A batch of `primitive` with explicit indices into m's positions.
  uint32_t addBatch(Primitive primitive, const Mesh& m, const std::vector<uint32_t>& indices, uint32_t transform,
                    Source source = {}, uint32_t state = 0);
};

// The cube [-1,1]^3 drawn as six quads, each the square of quad() at z = 1
// under its own rotation (R_i taking +z to the face's normal), composed with
// `view_mv`: six batches, six transforms.
void addCubeOfQuads(StreamBuilder& b, const Mat4& view_mv, Source source = {});
// The six rotations used by addCubeOfQuads.
std::array<Mat4, 6> cubeFaceRotations();

// A view matrix looking at the origin from a generic direction (3 cube faces
// visible) at distance d.
Mat4 genericView(double d = 6.0);

BuildOptions options(uint32_t needs = kNeedAll, double crease_degrees = 60.0, double tolerance = 1e-6);
// buildFrame with these needs and options.
Frame build(const Stream& s, uint32_t needs = kNeedAll, double crease_degrees = 60.0, double tolerance = 1e-6,
            FrameCache* cache = nullptr);

// ---------------------------------------------------------------------------
// Checks beyond checkFrame(): every contract point that can be checked from
// the Stream and the Frame alone. "" when sound, else every problem found
// (at most a few dozen lines).
std::string frameProblems(const Stream& s, const Frame& f, const BuildOptions& o);

// checkFrame() and frameProblems() together, each problem prefixed.
std::string soundness(const Stream& s, const Frame& f, const BuildOptions& o);

// Whether every float array of the frame is free of NaN and Inf (colours and
// texcoords aside: those are the program's).
bool allFinite(const Frame& f, std::string* where = nullptr);

// The first difference between two frames ("" if none). With
// ignore_cache_fields, cache_hits, Object::cached and times are not compared.
std::string diffFrames(const Frame& a, const Frame& b, bool ignore_cache_fields = true);

// Largest bounding-box side of the frame's locations.
double extentOf(const Frame& f);

// For each location of b, the index of the location of a within tol of it
// (the nearest), or kNone.
std::vector<uint32_t> matchLocations(const Frame& a, const Frame& b, double tol);

using EdgeKey = std::pair<uint32_t, uint32_t>;  // ascending location indices
// The edges of f with all bits of `flags` set, as location pairs renumbered
// through `map` (b -> a, from matchLocations; null: f's own numbering).
std::set<EdgeKey> edgeSet(const Frame& f, uint32_t flags = 0, const std::vector<uint32_t>* map = nullptr);
// Edge -> face count, renumbered the same way.
std::map<EdgeKey, uint32_t> edgeFaceCounts(const Frame& f, const std::vector<uint32_t>* map = nullptr);
// Vertex -> location partition as a canonical list: for each vertex, the
// index of the first vertex with the same location.
std::vector<uint32_t> locationPartition(const Frame& f);
// Euler characteristic V - E + F over used locations, edges and non-degenerate triangles.
int64_t euler(const Frame& f);

// ---------------------------------------------------------------------------
// Brute-force reference, O(n^2), in double from the Stream: eye-space
// corners (modelview applied, w divided), welded by union-find within an
// absolute distance (within a transform group: same projection, viewport
// and depth range), edges by location pair, face normals from the program's
// winding, facing (perspective: eye at the origin; orthographic: towards +z),
// silhouettes and creases after making the two faces' windings consistent,
// and angle-weighted corner normals split at the crease angle.
struct Reference {
  std::vector<Vec3> locations;
  struct Tri {
    std::array<uint32_t, 3> loc;  // reference locations
    Vec3 normal{0, 0, 0};         // unit, zero if degenerate or zero-area
    bool degenerate = false;
    bool front = false;
    double facing = 0;            // unit normal . unit direction to the eye
    std::array<Vec3, 3> corner_normal{};
    std::array<bool, 3> corner_ambiguous{};  // a neighbour within a hair of the crease angle
  };
  std::vector<Tri> tris;  // the stream's triangles in order, dropped ones left out
  uint64_t dropped = 0;
  std::map<EdgeKey, std::vector<uint32_t>> edge_faces;
  std::set<EdgeKey> silhouettes, creases;
  // Edges whose flag depends on rounding: a face nearly edge-on, or a
  // dihedral angle within a hair of the threshold.
  std::set<EdgeKey> ambiguous_silhouette, ambiguous_crease;
  std::set<EdgeKey> boundary, nonmanifold;
};
Reference bruteForce(const Stream& s, double crease_degrees, double weld_distance);

// Reference location for each frame location (nearest within tol) or kNone.
std::vector<uint32_t> matchToReference(const Reference& r, const Frame& f, double tol);

// A small deterministic PRNG (splitmix64), so tests do not depend on <random>'s
// distributions across standard libraries.
class Rng {
 public:
  explicit Rng(uint64_t seed) : s_(seed) {}
  uint64_t next();
  double uniform(double lo = 0.0, double hi = 1.0);
  uint32_t below(uint32_t n);

 private:
  uint64_t s_;
};

// A random rigid view: random rotation, then pushed to distance d.
Mat4 randomView(Rng& rng, double d);

}  // namespace restyle::scene::testing
