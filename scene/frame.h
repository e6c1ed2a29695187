// The Frame: a Stream rebuilt as a declarative scene (HijackGL §3, DESIGN.md
// "The Frame"): welded eye-space locations, vertices, triangles, segments and
// points, edges with their faces and flags (silhouette, crease, boundary,
// non-manifold, drawn), normals, screen positions and objects with ids that
// stay stable across frames.
//
// buildFrame() computes only what the needs mask asks for (and what that
// implies), and reuses the object-space meshes of geometry that did not
// change since an earlier frame from a FrameCache. Plain data, no GL or
// Vulkan types. Internals: build_internal.h.
#pragma once

#include <array>
#include <cstdint>
#include <list>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "scene/stream.h"

namespace restyle::scene {

// What a style needs built. Each step implies the ones it is computed from
// (closeNeeds); locations, vertices and primitives are always built.
enum Need : uint32_t {
  kNeedLocations = 1u << 0,      // welded locations, vertices, triangles, segments, points
  kNeedEdges = 1u << 1,          // edges with their faces; boundary, non-manifold, drawn flags
  kNeedFaceNormals = 1u << 2,    // unit eye-space face normals
  kNeedSilhouettes = 1u << 3,    // silhouette flags (implies edges, face normals)
  kNeedCreases = 1u << 4,        // crease flags (implies edges, face normals)
  kNeedVertexNormals = 1u << 5,  // the program's normals in eye space
  kNeedSmoothNormals = 1u << 6,  // angle-weighted normals per triangle corner, split at creases
  kNeedScreen = 1u << 7,         // window coordinates per vertex, near-plane aware
  kNeedObjects = 1u << 8,        // objects with stable ids
  kNeedAll = (1u << 9) - 1,
};
constexpr uint32_t kNeedCount = 9;
// The names used by `restyle info --needs` and Frame::computed, in bit order.
const char* needName(uint32_t bit_index);
// Adds the steps that the given ones are computed from.
uint32_t closeNeeds(uint32_t needs);
// Parses "edges,silhouettes" (or "all"); returns false with a reason on an unknown name.
bool parseNeeds(const std::string& list, uint32_t& needs, std::string& error);

struct BuildOptions {
  uint32_t needs = kNeedAll;
  // Welding tolerance, relative to the size of the geometry welded: points
  // closer than tolerance * extent weld; so does a scene and the same scene
  // scaled by any factor. Never below a few float ulps of the coordinates.
  // Welding is in two stages, each point joining the earliest location
  // within the tolerance (or becoming one):
  //  - each object (a run of batches under one modelview and projection)
  //    in object space (x/w, y/w, z/w), relative to the object's own
  //    extent: the mesh the FrameCache keeps;
  //  - then those locations in eye space across the whole frame (objects
  //    of one projection and viewport), relative to the extent of all of
  //    them: a cube drawn as six quads has 8 locations, and a tiny object
  //    in a huge scene may weld to itself.
  // An object whose eye-space box, grown by the tolerance, meets no other
  // object's, and whose modelview provably keeps its locations more than
  // the tolerance apart, cannot weld in the second stage: it skips it (and
  // keeps its cached edges), with exactly the result the weld would give.
  double weld_tolerance = 1e-6;
  double crease_degrees = 60.0;
};

constexpr uint32_t kNone = 0xffffffffu;

// Bits of Edge::flags.
enum EdgeFlag : uint32_t {
  kEdgeBoundary = 1u << 0,     // exactly one face
  kEdgeNonManifold = 1u << 1,  // three or more faces
  kEdgeSilhouette = 1u << 2,   // of its two faces one faces the eye and one faces away
  kEdgeCrease = 1u << 3,       // dihedral angle above the crease threshold
  kEdgeDrawn = 1u << 4,        // the program drew this edge as a line
};

// Bits of Triangle::flags.
enum TriangleFlag : uint32_t {
  kTriangleDegenerate = 1u << 0,  // fewer than three distinct locations: not in adjacency
  kTriangleFront = 1u << 1,       // faces the eye (set with silhouettes)
  kTriangleZeroArea = 1u << 2,    // three distinct locations on a line: no orientation
};

struct Vertex {
  uint32_t location = kNone;
  uint32_t normal = kNone;    // index into Frame::normals (the program's, object space -> eye space)
  uint32_t color = kNone;     // index into Frame::colors
  uint32_t texcoord = kNone;  // index into Frame::texcoords (unit 0)
  uint32_t batch = 0;         // the Stream batch it came from
};

struct Triangle {
  std::array<uint32_t, 3> v{kNone, kNone, kNone};     // vertices, in the program's winding
  std::array<uint32_t, 3> edge{kNone, kNone, kNone};  // edge k joins corners k and k+1
  uint32_t object = kNone;
  uint32_t flags = 0;
};

struct Segment {
  std::array<uint32_t, 2> v{kNone, kNone};
  uint32_t edge = kNone;
};

struct Edge {
  std::array<uint32_t, 2> location{kNone, kNone};  // ascending
  uint32_t face_count = 0;
  uint32_t first_face = 0;  // into Frame::edge_faces: face_count triangle indices
  uint32_t flags = 0;
};

struct Object {
  uint64_t id = 0;            // from a fingerprint of the object-space data: stable while it moves
  uint32_t transform = 0;     // Stream transform index
  uint32_t first_batch = 0, batch_count = 0;
  uint32_t first_triangle = 0, triangle_count = 0;
  bool cached = false;        // reused from the cache this frame
};

struct StepTime {
  std::string step;
  double ms = 0;
};

struct Frame {
  uint32_t computed = 0;  // Need bits built
  std::vector<StepTime> times;

  std::vector<std::array<float, 3>> locations;  // eye space
  std::vector<Vertex> vertices;
  std::vector<std::array<float, 3>> normals;    // unit eye space; zero when the program's normal was zero
  std::vector<std::array<float, 4>> colors;
  std::vector<std::array<float, 4>> texcoords;
  std::vector<Triangle> triangles;
  std::vector<Segment> segments;
  std::vector<uint32_t> points;                 // vertex indices
  uint64_t degenerate = 0;                      // triangles flagged degenerate
  uint64_t dropped = 0;                         // primitives dropped for NaN or Inf positions

  std::vector<Edge> edges;
  std::vector<uint32_t> edge_faces;
  uint64_t boundary = 0, nonmanifold = 0, silhouettes = 0, creases = 0;

  std::vector<std::array<float, 3>> face_normals;    // per triangle; zero for degenerate / zero-area
  std::vector<std::array<float, 3>> corner_normals;  // per triangle corner (3 per triangle)

  // Window coordinates (x, y in pixels, z in the depth range) and clip w per
  // vertex; w <= 0 means in front of no eye (behind it or on the near
  // plane): such a vertex has no screen position, and clipScreenSegment
  // gives the visible part of a segment.
  std::vector<std::array<float, 4>> screen;

  std::vector<Object> objects;
  uint64_t cache_hits = 0;

  // Set by buildFrame when it built this Frame through a FrameCache (0
  // otherwise). The next buildFrame into the same Frame with the same cache
  // then keeps whatever did not change: everything when neither the
  // geometry nor the matrices did, the topology (vertices, triangles,
  // segments, points, edges, edge_faces, attributes) when only matrices
  // did. A Frame edited in between must be clear()ed (which resets this)
  // before it is built into again.
  uint64_t build_stamp = 0;
  // New (unique in the process) whenever buildFrame rebuilds the topology
  // and attributes (vertices, primitives, edges, colours, texcoords, which
  // normals a vertex has); the same while a rebuild kept them (only the
  // matrices changed, or nothing did). What the GPU buffers' resident
  // geometry is keyed on (scene/gpu.h). 0 after clear().
  uint64_t topology_stamp = 0;
  // What the topology was built from when built through a FrameCache: the
  // objects' content keys, their batch ranges and the needs (0 without a
  // cache: unknown). Equal signatures and equal topology arrays mean the
  // same geometry in object space, even where the topology was rebuilt
  // (objects close enough to weld across are welded again every frame).
  uint64_t content_signature = 0;

  void clear();
};

class FrameCache;

// Builds frame from stream with only the steps options.needs implies.
// cache may be null; when given, objects whose data did not change since it
// last saw them (the same content: source ids and versions are not enough,
// see build.cpp) reuse their object-space mesh, edges and adjacency, and a
// frame built again into the same Frame keeps what did not change (see
// Frame::build_stamp). Large frames use a second thread for some steps;
// the result does not depend on it.
void buildFrame(const Stream& stream, const BuildOptions& options, Frame& frame, FrameCache* cache = nullptr);

// Checks the Frame's structure (every index in range, faces reference their
// edges, edges their locations, counts add up); returns "" when sound.
std::string checkFrame(const Frame& frame);

// Clips the segment between two vertices against the near plane in clip
// space and returns its window coordinates; false when nothing is in front.
bool clipScreenSegment(const Stream& stream, const Frame& frame, uint32_t v0, uint32_t v1,
                       std::array<float, 3>& a, std::array<float, 3>& b);

// Object-space meshes of earlier frames, least recently used dropped first
// once over the byte budget, and the working arrays of the last frame built
// through it (not counted in the budget). Not thread-safe: one cache per
// thread that builds frames.
class FrameCache {
 public:
  explicit FrameCache(size_t max_bytes = size_t(256) << 20) : max_bytes_(max_bytes) {}
  size_t bytes() const { return bytes_; }
  size_t entries() const { return map_.size(); }
  void clear();

  struct Mesh;  // defined in build_internal.h
  struct Work;  // the last frame built through this cache; defined in cache.cpp
  // Internal: used by buildFrame.
  std::shared_ptr<const Mesh> find(uint64_t key);
  std::shared_ptr<const Mesh> insert(uint64_t key, Mesh&& mesh);
  std::shared_ptr<const Mesh> insert(uint64_t key, std::shared_ptr<Mesh> mesh);
  // Internal: recounts the bytes of an entry buildFrame added to (then
  // drops others, least recently used first, while over the budget).
  void refresh(uint64_t key);
  // Internal: buildFrame's working memory for the last frame it built here.
  Work& work();

 private:
  std::shared_ptr<Work> work_;
  size_t max_bytes_, bytes_ = 0;
  std::list<uint64_t> lru_;
  std::unordered_map<uint64_t, std::pair<std::list<uint64_t>::iterator, std::shared_ptr<Mesh>>> map_;
};

}  // namespace restyle::scene
